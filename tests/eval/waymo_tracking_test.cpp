#include "mot3d/eval/waymo_tracking.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/pipeline/waymo_eval.hpp"

namespace mot3d::eval {
namespace {

using io::WaymoType;

io::WaymoObject box(std::int64_t t, double x, const std::string& id, WaymoType type = WaymoType::kVehicle) {
  io::WaymoObject o;
  o.context_name = "ctx";
  o.timestamp_micros = t;
  o.center_x = x;
  o.center_y = 0.0;
  o.center_z = 1.0;
  o.length = 4.0;
  o.width = 2.0;
  o.height = 2.0;
  o.type = type;
  o.id = id;
  o.tracking_difficulty = 1;
  return o;
}

struct Case {
  WaymoEvalInput input;
  void gt(const io::WaymoObject& o) { input.add_ground_truth(o); }
  void pd(const io::WaymoObject& o) { input.add_prediction(o); }
  std::vector<WaymoBreakdown> run() {
    const std::vector<WaymoContext> contexts = std::move(input).finish();
    return evaluate_waymo_tracking(contexts);
  }
};

const WaymoBreakdown& line(const std::vector<WaymoBreakdown>& b, std::string_view name) {
  for (const WaymoBreakdown& x : b) {
    if (x.name == name) return x;
  }
  throw std::runtime_error(fmt::format("no line {}", name));
}

// Counts at cutoff 0 (every prediction kept).
const WaymoCounts& at0(const std::vector<WaymoBreakdown>& b, std::string_view name) {
  return line(b, name).per_cutoff[0];
}

constexpr std::string_view kVehicle1 = "OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1";
constexpr std::string_view kVehicle2 = "OBJECT_TYPE_TYPE_VEHICLE_LEVEL_2";

TEST(WaymoTracking, ScoreCutoffsAreTheOfficialFloats) {
  EXPECT_EQ(waymo_score_cutoff(0), 0.0f);
  EXPECT_EQ(waymo_score_cutoff(47), 0.47f);
  EXPECT_EQ(waymo_score_cutoff(100), 1.0f);
  EXPECT_EQ(ostream_float(0.679076672f), "0.679077");
  EXPECT_EQ(ostream_float(0.0f), "0");
  EXPECT_EQ(ostream_float(0.5f), "0.5");
  EXPECT_EQ(ostream_float(1.25e-5f), "1.25e-05");
}

TEST(WaymoTracking, APerfectTrackScoresMotaOneAndMotpOfItsOffset) {
  Case c;
  for (int t = 0; t < 3; ++t) {
    c.gt(box(t, 10.0 + t, "o1"));
    c.pd(box(t, 10.2 + t, "h1"));  // shifted 0.2 m along its 4 m length: IoU 3.8 / 4.2
  }
  const auto b = c.run();
  const WaymoBreakdown& v = line(b, kVehicle1);
  EXPECT_EQ(v.cutoff, 0);
  EXPECT_FLOAT_EQ(v.mota, 1.0f);
  EXPECT_NEAR(v.motp, 1.0 - 3.8 / 4.2, 1e-6);
  EXPECT_EQ(v.per_cutoff[0].num_matches, 3);
  // The range line of 10-12 m holds them all; the others have no ground truth.
  EXPECT_EQ(line(b, "RANGE_TYPE_VEHICLE_[0, 30)_LEVEL_1").per_cutoff[0].num_matches, 3);
  EXPECT_EQ(line(b, "RANGE_TYPE_VEHICLE_[30, 50)_LEVEL_1").cutoff, -1);
  EXPECT_EQ(line(b, "OBJECT_TYPE_TYPE_PEDESTRIAN_LEVEL_2").mota, 0.0f);
  EXPECT_EQ(b.size(), static_cast<std::size_t>(kWaymoBreakdowns));
  EXPECT_EQ(b[0].name, kVehicle1);
  EXPECT_EQ(b[8].name, "RANGE_TYPE_VEHICLE_[0, 30)_LEVEL_1");
  EXPECT_EQ(b[31].name, "RANGE_TYPE_CYCLIST_[50, +inf)_LEVEL_2");
}

TEST(WaymoTracking, AVehicleNeedsIou07APedestrianHalf) {
  Case c;
  // Shifted 1 m along 4 m: IoU 3 / 5 = 0.6, below the vehicle threshold, above the pedestrian one.
  c.gt(box(0, 10.0, "car"));
  c.pd(box(0, 11.0, "h-car"));
  c.gt(box(0, -10.0, "ped", WaymoType::kPedestrian));
  c.pd(box(0, -11.0, "h-ped", WaymoType::kPedestrian));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 0);
  EXPECT_EQ(at0(b, kVehicle1).num_fps, 1);
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 1);
  EXPECT_EQ(at0(b, "OBJECT_TYPE_TYPE_PEDESTRIAN_LEVEL_1").num_matches, 1);
}

TEST(WaymoTracking, ATypeMismatchNeverMatches) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.pd(box(0, 10.0, "h1", WaymoType::kCyclist));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 1);
  EXPECT_EQ(at0(b, "OBJECT_TYPE_TYPE_CYCLIST_LEVEL_2").num_fps, 1);
}

TEST(WaymoTracking, AnIdSwitchIsAMismatch) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.pd(box(0, 10.0, "h1"));
  c.gt(box(1, 10.0, "o1"));
  c.pd(box(1, 10.0, "h2"));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 2);
  EXPECT_EQ(at0(b, kVehicle1).num_mismatches, 1);
}

// The official test Mismatch_GT_Eviction: t0 o1->h1, o2->h2; t1 o1->h2 with o2 gone: o1 changed track (1) and
// h2 left an object that is not in the frame (1).
void add_eviction_case(Case& c) {
  c.gt(box(0, 10.0, "o1"));
  c.gt(box(0, 20.0, "o2"));
  c.pd(box(0, 10.0, "h1"));
  c.pd(box(0, 20.0, "h2"));
  c.gt(box(1, 10.0, "o1"));
  c.pd(box(1, 10.0, "h2"));
}

TEST(WaymoTracking, ATrackTakenFromAnAbsentObjectIsASecondMismatch) {
  Case c;
  add_eviction_case(c);
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_mismatches, 2);
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 0);
}

// t1 o1->h2 with o2 still there, unmatched: o2 is a miss, not also a mismatch.
TEST(WaymoTracking, ATrackTakenFromAMissedObjectIsOneMismatch) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.gt(box(0, 20.0, "o2"));
  c.pd(box(0, 10.0, "h1"));
  c.pd(box(0, 20.0, "h2"));
  c.gt(box(1, 10.0, "o1"));
  c.gt(box(1, 20.0, "o2"));
  c.pd(box(1, 10.0, "h2"));
  // t2: h2 back on o2. o2 was evicted at t1 (its track was taken), so this is not a mismatch for o2; h2 was
  // last on o1, which is in the frame (missed): no second count either.
  c.gt(box(2, 10.0, "o1"));
  c.gt(box(2, 20.0, "o2"));
  c.pd(box(2, 20.0, "h2"));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_mismatches, 1);
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 2);
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 4);
}

TEST(WaymoTracking, AKeptPairStaysThoughAnotherFitsBetter) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.pd(box(0, 10.0, "h1"));
  // t1: h1 still overlaps o1 enough (IoU 3.6 / 4.4 > 0.7), h2 fits better; the last pair is kept.
  c.gt(box(1, 10.0, "o1"));
  c.pd(box(1, 10.4, "h1"));
  c.pd(box(1, 10.0, "h2"));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_mismatches, 0);
  EXPECT_EQ(at0(b, kVehicle1).num_fps, 1);
  EXPECT_NEAR(at0(b, kVehicle1).matching_cost, 1.0 - 3.6 / 4.4, 1e-6);
}

TEST(WaymoTracking, TheRestAreMatchedByMaximumTotalIou) {
  Case c;
  // h1 overlaps both; greedy on h1 would take o1 (the best pair) and leave o2 alone.
  c.gt(box(0, 10.0, "o1"));
  c.gt(box(0, 10.9, "o2"));
  c.pd(box(0, 10.5, "h1"));
  c.pd(box(0, 11.0, "h2"));
  const auto b = c.run();
  // h1-o1: 3.5/4.5 = .778, h1-o2: 3.6/4.4 = .818, h2-o2: 3.9/4.1 = .951, h2-o1 3/5 (no). Best total: h1-o1 + h2-o2.
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 2);
  EXPECT_NEAR(at0(b, kVehicle1).matching_cost, (1.0 - 3.5 / 4.5) + (1.0 - 3.9 / 4.1), 1e-6);
}

TEST(WaymoTracking, ARepeatedTrackIdInAFrameIsDroppedNotCounted) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.pd(box(0, 10.0, "h1"));
  c.pd(box(0, 40.0, "h1"));  // the same ID again, far away: dropped, not a false positive
  c.pd(box(0, 60.0, "h3"));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_fps, 1);
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 1);
  // The first of the repeats is kept: with it below the cutoff, the second one is the one kept.
  Case d;
  d.gt(box(0, 10.0, "o1"));
  io::WaymoObject low = box(0, 40.0, "h1");
  low.score = 0.2f;
  d.pd(low);
  io::WaymoObject high = box(0, 10.0, "h1");
  high.score = 0.9f;
  d.pd(high);
  const auto e = d.run();
  EXPECT_EQ(line(e, kVehicle1).per_cutoff[0].num_matches, 0);  // the far one kept: an FP and a miss
  EXPECT_EQ(line(e, kVehicle1).per_cutoff[0].num_fps, 1);
  EXPECT_EQ(line(e, kVehicle1).per_cutoff[50].num_matches, 1);  // above 0.2 the near one is first
  EXPECT_EQ(line(e, kVehicle1).cutoff, 21);                     // the lowest cutoff of MOTA 1
}

TEST(WaymoTracking, ANoLabelZoneBoxIsNoFalsePositive) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  io::WaymoObject nlz = box(0, 40.0, "h9");
  nlz.overlap_with_nlz = true;
  c.pd(nlz);
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_fps, 0);
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 1);
}

TEST(WaymoTracking, AnUnmatchedLevel2ObjectIsNotCountedAtLevel1) {
  Case c;
  io::WaymoObject hard = box(0, 10.0, "o1");
  hard.tracking_difficulty = 2;
  c.gt(hard);
  io::WaymoObject hard_found = box(0, 20.0, "o2");
  hard_found.tracking_difficulty = 2;
  c.gt(hard_found);
  c.pd(box(0, 20.0, "h2"));
  c.gt(box(0, 30.0, "o3"));  // LEVEL_1, missed
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_objects_gt, 2);  // o2 (matched) and o3
  EXPECT_EQ(at0(b, kVehicle1).num_misses, 1);
  EXPECT_EQ(at0(b, kVehicle2).num_objects_gt, 3);
  EXPECT_EQ(at0(b, kVehicle2).num_misses, 2);
  EXPECT_FLOAT_EQ(line(b, kVehicle1).mota, 0.5f);
}

TEST(WaymoTracking, RangeLinesSplitPairsAcrossABinEdge) {
  Case c;
  c.gt(box(0, 29.9, "o1"));
  c.pd(box(0, 30.1, "h1"));
  const auto b = c.run();
  EXPECT_EQ(at0(b, kVehicle1).num_matches, 1);
  EXPECT_EQ(at0(b, "RANGE_TYPE_VEHICLE_[0, 30)_LEVEL_1").num_misses, 1);
  EXPECT_EQ(at0(b, "RANGE_TYPE_VEHICLE_[30, 50)_LEVEL_1").num_fps, 1);
}

TEST(WaymoTracking, TheCutoffOfHighestMotaIsTakenTheLowestOnATie) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  io::WaymoObject good = box(0, 10.0, "h1");
  good.score = 0.8f;
  c.pd(good);
  io::WaymoObject clutter = box(0, 50.0, "h2");
  clutter.score = 0.3f;
  c.pd(clutter);
  const auto b = c.run();
  const WaymoBreakdown& v = line(b, kVehicle1);
  EXPECT_EQ(v.cutoff, 31);  // 0.31 drops the clutter, keeps the match
  EXPECT_FLOAT_EQ(v.score_cutoff, 0.31f);
  EXPECT_FLOAT_EQ(v.mota, 1.0f);
  EXPECT_EQ(v.per_cutoff[30].num_fps, 1);  // 0.30 keeps a score of exactly 0.3
}

TEST(WaymoTracking, NoCutoffAboveZeroMotaGivesZeros) {
  Case c;
  c.gt(box(0, 10.0, "o1"));
  c.pd(box(0, 40.0, "h1"));
  c.pd(box(0, 60.0, "h2"));
  const auto b = c.run();
  const WaymoBreakdown& v = line(b, kVehicle1);
  EXPECT_EQ(v.cutoff, -1);
  EXPECT_EQ(v.mota, 0.0f);
  EXPECT_EQ(v.miss, 0.0f);
  EXPECT_NE(waymo_official_printout(b).find("OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1: [MOTA 0] [MOTP 0] [Miss 0] "
                                            "[Mismatch 0] [FP 0]\n"),
            std::string::npos);
}

TEST(WaymoTracking, TwoGroundTruthBoxesOfOneIdInAFrameAreRefused) {
  Case c;
  c.gt(box(5, 10.0, "o1"));
  c.gt(box(5, 20.0, "o1"));
  try {
    (void)c.run();
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("context ctx, frame 5: two ground-truth TYPE_VEHICLE boxes with the ID \"o1\""),
        std::string::npos)
        << e.what();
  }
  // Of two types, they are two objects to the official tool: accepted.
  Case d;
  d.gt(box(5, 10.0, "o1"));
  d.gt(box(5, 20.0, "o1", WaymoType::kSign));
  EXPECT_NO_THROW((void)d.run());
}

TEST(WaymoTracking, FramesAreTakenInTimeOrderWhateverTheFileOrder) {
  Case a, b;
  const std::vector<std::pair<std::int64_t, std::string>> seq{{0, "h1"}, {1, "h2"}, {2, "h2"}};
  for (const auto& [t, id] : seq) {
    a.gt(box(t, 10.0, "o1"));
    a.pd(box(t, 10.0, id));
  }
  for (auto it = seq.rbegin(); it != seq.rend(); ++it) {
    b.pd(box(it->first, 10.0, it->second));
    b.gt(box(it->first, 10.0, "o1"));
  }
  EXPECT_EQ(at0(a.run(), kVehicle1).num_mismatches, 1);
  EXPECT_EQ(at0(b.run(), kVehicle1).num_mismatches, 1);
}

std::vector<WaymoIdentityFigures> identity_of(Case& c) {
  const std::vector<WaymoContext> contexts = std::move(c.input).finish();
  const std::vector<WaymoBreakdown> b = evaluate_waymo_tracking(contexts);
  return waymo_hota_idf1(contexts, b);
}

TEST(WaymoTrackingIdentity, ASwitchHalfWayHalvesIdf1AndAssA) {
  Case c;
  for (int t = 0; t < 4; ++t) {
    c.gt(box(t, 10.0, "o1"));
    c.pd(box(t, 10.0, t < 2 ? "h1" : "h2"));
  }
  io::WaymoObject nlz = box(1, 40.0, "h9");  // in a no-label zone, on no object: left out
  nlz.overlap_with_nlz = true;
  c.pd(nlz);
  const auto f = identity_of(c);
  ASSERT_EQ(f.size(), 4U);
  const WaymoIdentityFigures& v = f[0];
  EXPECT_EQ(v.type, WaymoType::kVehicle);
  EXPECT_EQ(v.ground_truth_boxes, 4);
  EXPECT_EQ(v.prediction_boxes, 4);
  // IDTP 2 of 4 and 4: IDF1 = 2 * 2 / (4 + 4).
  EXPECT_EQ(v.identity.IDTP, 2);
  EXPECT_DOUBLE_EQ(v.identity.IDF1, 0.5);
  // Every box matched at IoU 1 (DetA 1); each pair's TPA 2 of 4 (AssA 1/2): HOTA sqrt(1/2) at every alpha.
  EXPECT_NEAR(HotaResult::mean(v.hota.DetA), 1.0, 1e-12);
  EXPECT_NEAR(HotaResult::mean(v.hota.AssA), 0.5, 1e-12);
  EXPECT_NEAR(HotaResult::mean(v.hota.HOTA), std::sqrt(0.5), 1e-12);
  EXPECT_TRUE(std::isnan(HotaResult::mean(f[1].hota.HOTA)));  // no pedestrian at all
}

TEST(WaymoTrackingIdentity, PredictionsBelowTheLinesCutoffAreLeftOut) {
  Case c;
  for (int t = 0; t < 3; ++t) {
    c.gt(box(t, 10.0, "o1"));
    io::WaymoObject good = box(t, 10.0, "h1");
    good.score = 0.9f;
    c.pd(good);
    io::WaymoObject clutter = box(t, 50.0, "h2");
    clutter.score = 0.2f;
    c.pd(clutter);
  }
  const auto f = identity_of(c);
  EXPECT_FLOAT_EQ(f[0].score_cutoff, 0.21f);
  EXPECT_EQ(f[0].prediction_boxes, 3);
  EXPECT_DOUBLE_EQ(f[0].identity.IDF1, 1.0);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The reference: official_metrics.txt is the stdout of the official compute_tracking_metrics_main (waymo-research/
// waymo-open-dataset at 99a4cb3f, unmodified) on this set; official_dump.txt the same library's chosen cutoffs and
// raw counts (../shared/data/reference/waymo_synth/README.md says how they were made).
TEST(WaymoTrackingErrors, EachCountedErrorIsLocatedOnItsFrameAndBox) {
  // The case of ATrackTakenFromAnAbsentObjectIsASecondMismatch, and a miss and a false positive in frame 2.
  Case c;
  add_eviction_case(c);
  c.gt(box(2, 10.0, "o1"));
  c.pd(box(2, 40.0, "h2"));
  const std::vector<WaymoContext> contexts = std::move(c.input).finish();
  const std::vector<WaymoBreakdown> b = evaluate_waymo_tracking(contexts);
  const std::vector<WaymoError> errors = locate_waymo_errors(contexts[0], b);
  ASSERT_EQ(errors.size(), 4u);
  EXPECT_EQ(errors[0].frame, 1u);
  EXPECT_EQ(errors[0].kind, WaymoErrorKind::kMismatch);
  EXPECT_EQ(errors[1].kind, WaymoErrorKind::kMismatch);
  EXPECT_EQ(errors[0].box, &contexts[0].frames[1].predictions[0]);
  EXPECT_EQ(errors[2].frame, 2u);
  EXPECT_EQ(errors[2].kind, WaymoErrorKind::kFalsePositive);
  EXPECT_EQ(errors[2].box->center_x, 40.0);
  EXPECT_EQ(errors[3].kind, WaymoErrorKind::kMiss);
  EXPECT_EQ(errors[3].box, &contexts[0].frames[2].ground_truth[0]);
}

TEST(WaymoTrackingErrors, TheLocatedErrorsAddUpToEachLevel2LinesCounts) {
  MOT3D_REQUIRE_DATA(data);
  const std::filesystem::path dir = data / "reference" / "waymo_synth";
  WaymoEvalInput input;
  io::for_each_waymo_object(dir / "gt.bin", [&](io::WaymoObject&& o, std::size_t) { input.add_ground_truth(o); });
  io::for_each_waymo_object(dir / "pred.bin", [&](io::WaymoObject&& o, std::size_t) { input.add_prediction(o); });
  const std::vector<WaymoContext> contexts = std::move(input).finish();
  const std::vector<WaymoBreakdown> lines = evaluate_waymo_tracking(contexts);
  std::map<std::pair<WaymoType, WaymoErrorKind>, std::int64_t> located;
  for (const WaymoContext& c : contexts) {
    for (const WaymoError& e : locate_waymo_errors(c, lines)) {
      ASSERT_LT(e.frame, c.frames.size());
      const auto& boxes =
          e.kind == WaymoErrorKind::kMiss ? c.frames[e.frame].ground_truth : c.frames[e.frame].predictions;
      ASSERT_TRUE(e.box >= boxes.data() && e.box < boxes.data() + boxes.size());
      ++located[{e.box->type, e.kind}];
    }
  }
  int checked = 0;
  for (const WaymoBreakdown& b : lines) {
    if (b.range >= 0 || b.level != 2) continue;
    ASSERT_GE(b.cutoff, 0) << b.name;
    const WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
    EXPECT_EQ((located[{b.type, WaymoErrorKind::kMiss}]), m.num_misses) << b.name;
    EXPECT_EQ((located[{b.type, WaymoErrorKind::kFalsePositive}]), m.num_fps) << b.name;
    EXPECT_EQ((located[{b.type, WaymoErrorKind::kMismatch}]), m.num_mismatches) << b.name;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  EXPECT_GT((located[{WaymoType::kVehicle, WaymoErrorKind::kMismatch}]), 0);  // the set has ID switches
}

TEST(WaymoTrackingReference, SynthSetPrintsTheOfficialToolsLinesByteForByte) {
  MOT3D_REQUIRE_DATA(data);
  const std::filesystem::path dir = data / "reference" / "waymo_synth";
  WaymoEvalRequest r;
  r.ground_truth = dir / "gt.bin";
  r.results = dir / "pred.bin";
  const WaymoEvalRun run = run_waymo_evaluation(r);
  EXPECT_EQ(run.ground_truth_boxes, 4938);
  EXPECT_EQ(run.prediction_boxes, 4747);
  EXPECT_EQ(waymo_official_printout(run.breakdowns), slurp(dir / "official_metrics.txt"));

  // Every line's cutoff and counts there, as the official library's dump gives them.
  std::istringstream dump(slurp(dir / "official_dump.txt"));
  std::string text;
  std::size_t i = 0;
  while (std::getline(dump, text)) {
    ASSERT_LT(i, run.breakdowns.size());
    const WaymoBreakdown& b = run.breakdowns[i++];
    EXPECT_EQ(text.substr(0, text.find(':')), b.name);
    const auto field = [&](std::string_view key) {
      const std::size_t at = text.find(fmt::format(" {}=", key));
      EXPECT_NE(at, std::string::npos) << key;
      return std::stod(text.substr(at + key.size() + 2));
    };
    ASSERT_GE(b.cutoff, 0) << b.name;
    const WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
    EXPECT_FLOAT_EQ(b.score_cutoff, static_cast<float>(field("score_cutoff"))) << b.name;
    EXPECT_EQ(m.num_objects_gt, static_cast<std::int64_t>(field("gt"))) << b.name;
    EXPECT_EQ(m.num_matches, static_cast<std::int64_t>(field("matches"))) << b.name;
    EXPECT_EQ(m.num_misses, static_cast<std::int64_t>(field("misses"))) << b.name;
    EXPECT_EQ(m.num_fps, static_cast<std::int64_t>(field("fps"))) << b.name;
    EXPECT_EQ(m.num_mismatches, static_cast<std::int64_t>(field("mismatches"))) << b.name;
    EXPECT_NEAR(m.matching_cost, field("matching_cost"), 1e-5) << b.name;
    // The num_objects_gt the official metrics keep is the last cutoff's with ground truth (1.00 here).
    EXPECT_EQ(b.per_cutoff[100].num_objects_gt, static_cast<std::int64_t>(field("num_objects_gt"))) << b.name;
  }
  EXPECT_EQ(i, run.breakdowns.size());

  // The figures do not depend on the threads.
  r.threads = 2;
  EXPECT_EQ(waymo_official_printout(run_waymo_evaluation(r).breakdowns), slurp(dir / "official_metrics.txt"));
}

// The repository's own fake files of 2019 (tests/data/waymo_fake_2019/README.md): the tool's header comment.
TEST(WaymoTrackingReference, Fake2019FilesPrintTheToolsHeaderComment) {
  const std::filesystem::path dir = std::filesystem::path(MOT3D_TEST_FIXTURES) / "waymo_fake_2019";
  WaymoEvalRequest r;
  r.ground_truth = dir / "fake_ground_truths.bin";
  r.results = dir / "fake_predictions.bin";
  EXPECT_EQ(waymo_official_printout(run_waymo_evaluation(r).breakdowns), slurp(dir / "expected_stdout.txt"));
}

}  // namespace
}  // namespace mot3d::eval
