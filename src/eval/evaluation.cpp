#include "mot3d/eval/evaluation.hpp"

namespace mot3d::eval {

ClassEvaluation evaluate_all(const std::vector<EvalSequence>& sequences,
                             const EvalClass& cls,
                             const EvalOptions& options,
                             bool per_sequence) {
  ClassEvaluation e;
  e.kitti = evaluate_class(sequences, cls, options);
  e.families = evaluate_families(sequences, cls, options);
  if (per_sequence) {
    for (const EvalSequence& s : sequences) e.kitti_per_sequence.push_back(evaluate_class({s}, cls, options));
  }
  return e;
}

}  // namespace mot3d::eval
