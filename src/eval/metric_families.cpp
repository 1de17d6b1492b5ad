#include "mot3d/eval/metric_families.hpp"

namespace mot3d::eval {

FamilyResult evaluate_families(const std::vector<EvalSequence>& sequences,
                               const EvalClass& cls,
                               const EvalOptions& options) {
  FamilyResult r;
  r.cls = cls;
  const double threshold = similarity_threshold(options);
  std::vector<HotaResult> h;
  std::vector<ClearMotResult> c;
  std::vector<IdentityResult> id;
  for (const EvalSequence& s : sequences) {
    check_type_words(s);
    const MatchedSequence m = preprocess_kitti(s, cls, options);
    FamilyScores f;
    f.sequence = s.name;
    f.hota = hota(m);
    f.clear = clear_mot(m, threshold);
    f.identity = identity(m, threshold);
    f.dets = m.num_tracker_dets;
    f.gt_dets = m.num_gt_dets;
    f.ids = m.num_tracker_ids;
    f.gt_ids = m.num_gt_ids;
    h.push_back(f.hota);
    c.push_back(f.clear);
    id.push_back(f.identity);
    r.combined.dets += f.dets;
    r.combined.gt_dets += f.gt_dets;
    r.combined.ids += f.ids;
    r.combined.gt_ids += f.gt_ids;
    r.per_sequence.push_back(std::move(f));
  }
  r.combined.sequence = "COMBINED";
  r.combined.hota = combine_hota(h);
  r.combined.clear = combine_clear_mot(c);
  r.combined.identity = combine_identity(id);
  return r;
}

}  // namespace mot3d::eval
