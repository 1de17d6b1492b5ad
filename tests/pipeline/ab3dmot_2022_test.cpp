// `--compat ab3dmot-2022`: the AB3DMOT 2022 release's frame range, ID order and ego compensation, each
// rule on hand-made input, then the release's own tracks (../shared/data/reference/ab3dmot_2022_car_val_*,
// written by xinshuoweng/AB3DMOT 61f3bd7 main.py from the shared oxts; see the data's README) and its
// published table.

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

constexpr auto det_line = testing::detection_line;

std::vector<std::pair<int, std::int64_t>> frames_and_ids(const SequenceTracks& s) {
  std::vector<std::pair<int, std::int64_t>> out;
  for (const TrackedObject& o : s.objects) out.emplace_back(o.frame, o.id);
  return out;
}

TEST(FrameRange, TheWholeSequenceCountsTheWarmUpFromItsFirstFrameAndReportsTheCoastingEnd) {
  // One car detected in frames 5-7 of a 12-frame sequence; kitti-2020's Car: min_hits 3, max_age 2.
  TempDir dir;
  write_text(dir / "d/0000.txt", det_line(5, 2, 0, 10) + det_line(6, 2, 0, 10.5) + det_line(7, 2, 0, 11));
  std::vector<SequenceDetections> seqs = read_detection_folders({dir / "d"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  // Detection range: frames 5-7 are the tracker's first three, the warm-up, so all three are reported.
  const TrackRunResult detections = track_sequences(seqs, options);
  EXPECT_EQ(frames_and_ids(detections.sequences[0]),
            (std::vector<std::pair<int, std::int64_t>>{{5, 1}, {6, 1}, {7, 1}}));
  // The whole sequence: frame 5 is the sixth, past the warm-up; the track is reported from its third hit
  // and once more while it coasts (frame 8), as the release writes it.
  options.frame_range = FrameRange::kSequence;
  EXPECT_THROW((void)track_sequences(seqs, options), std::invalid_argument);  // no range known
  seqs[0].first_frame = 0;
  seqs[0].end_frame = 12;
  const TrackRunResult sequence = track_sequences(seqs, options);
  EXPECT_EQ(frames_and_ids(sequence.sequences[0]), (std::vector<std::pair<int, std::int64_t>>{{7, 1}, {8, 1}}));
  EXPECT_EQ(sequence.sequences[0].first_frame, 0);
  EXPECT_EQ(sequence.sequences[0].frames, 12);
  seqs[0].end_frame = 7;  // a detection past the range
  EXPECT_THROW((void)track_sequences(seqs, options), std::invalid_argument);
}

TEST(FrameRange, TheSeqmapGivesTheSequencesRange) {
  TempDir dir;
  write_text(dir / "d/0004.txt", det_line(3, 2, 0, 10));
  write_text(dir / "seqmap.txt", "0004 empty 000000 000009\n");
  const auto seqs =
      read_detection_folders({dir / "d"}, kitti_dataset(), io::read_seqmap((dir / "seqmap.txt").string()));
  EXPECT_EQ(seqs[0].first_frame, 0);
  EXPECT_EQ(seqs[0].end_frame, 9);
}

TEST(IdOrder, ClassMajorNumbersEveryClassOverTheSequencesInTurn) {
  TempDir dir;
  for (const char* seq : {"0000", "0001"}) {
    write_text(dir / "car" / (std::string(seq) + ".txt"), det_line(0, 2, 0, 10));
    write_text(dir / "ped" / (std::string(seq) + ".txt"), det_line(0, 1, 3, 8));
  }
  const auto seqs = read_detection_folders({dir / "car", dir / "ped"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car"), *find_preset("kitti-2020")->find("Pedestrian")};
  const auto ids = [&] {
    std::set<std::tuple<std::string, int, std::int64_t>> out;
    for (const SequenceTracks& s : track_sequences(seqs, options).sequences) {
      for (const TrackedObject& o : s.objects) out.emplace(s.name, o.class_index, o.id);
    }
    return out;
  };
  using Ids = std::set<std::tuple<std::string, int, std::int64_t>>;
  EXPECT_EQ(ids(), (Ids{{"0000", 0, 1}, {"0000", 1, 2}, {"0001", 0, 3}, {"0001", 1, 4}}));
  options.id_order = IdOrder::kClassMajor;
  EXPECT_EQ(ids(), (Ids{{"0000", 0, 1}, {"0001", 0, 2}, {"0000", 1, 3}, {"0001", 1, 4}}));
}

io::KittiCalib identity_chain(double imu_scale = 1.0) {
  io::KittiCalib calib;
  Eigen::Matrix<double, 3, 4> m = Eigen::Matrix<double, 3, 4>::Zero();
  m.leftCols<3>().setIdentity();
  calib.Tr_velo_to_cam = m;
  m.leftCols<3>() *= imu_scale;
  calib.Tr_imu_to_velo = m;
  return calib;
}

TEST(Ab3dmot2022Ego, TheReleasesRotationIsRPreviousTimesRCurrentInverseNotTheRigidOne) {
  // With rect = imu (an identity chain): packet 0 rolled by a, packet 1 turned by b about up and 1 m
  // higher. The release maps a point of frame 0 into frame 1 by Rx(a) Rz(b)^T and R_1^T (t_0 - t_1) =
  // (0, 0, -1); a rigid change of frame would rotate by Rz(b)^T Rx(a).
  const double a = 0.3, b = 0.2;
  const std::string rest = " 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0";
  const std::string text = fmt::format("49 8.4 100 {} 0 0{}\n49 8.4 101 0 0 {}{}\n", a, rest, b, rest);
  const std::vector<AffineTransform> m = io::parse_ab3dmot_2022_centre_motion(text, "o.txt", identity_chain(), "c");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_TRUE(m[0].linear.isIdentity(0.0));
  EXPECT_TRUE(m[0].translation.isZero(0.0));
  const Eigen::Matrix3d rx = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(b, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(m[1].linear.isApprox(rx * rz.transpose(), 1e-12));
  EXPECT_GT((m[1].linear - rz.transpose() * rx).cwiseAbs().maxCoeff(), 0.01);
  EXPECT_TRUE(m[1].translation.isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
}

TEST(Ab3dmot2022Ego, PointsGoToTheImuThroughTransposedRotationsAndBackThroughTheMatricesAsGiven) {
  // Two equal packets (no motion) and Tr_imu_to_velo = s I: inverse_rigid_trans takes its inverse as the
  // transpose, s I, so a point comes back scaled by s^2, not unchanged.
  const std::string line = "49 8.4 100 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  const double s = 1.0001;
  const auto m = io::parse_ab3dmot_2022_centre_motion(line + line, "o.txt", identity_chain(s), "c");
  EXPECT_TRUE(m[1].linear.isApprox(Eigen::Matrix3d::Identity() * s * s, 1e-14));
  EXPECT_THROW((void)io::parse_ab3dmot_2022_centre_motion(line, "o.txt", io::KittiCalib{}, "c"), io::ParseError);
  EXPECT_THROW((void)io::parse_ab3dmot_2022_centre_motion("", "o.txt", identity_chain(), "c"), io::ParseError);
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> fields_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

struct Compared {
  std::size_t lines = 0;
  std::size_t last_digit = 0;  ///< lines differing only in the last printed digit of x, y or z
};

/// Compares `ours`/data/<seq>.txt with every file of the reference folder: the same files and lines,
/// each line equal but, at most, for a difference of one in the sixth decimal of x, y or z.
Compared compare_with(const fs::path& ours, const fs::path& reference) {
  Compared c;
  std::set<std::string> names, mine;
  for (const auto& e : fs::directory_iterator(reference)) names.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(ours / "data")) mine.insert(e.path().filename().string());
  EXPECT_EQ(mine, names);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const auto a = lines_of(ours / "data" / name), b = lines_of(reference / name);
    EXPECT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i, ++c.lines) {
      if (a[i] == b[i]) continue;
      const auto fa = fields_of(a[i]), fb = fields_of(b[i]);
      bool last_digit = fa.size() == 18 && fb.size() == 18;
      for (std::size_t k = 0; last_digit && k < 18; ++k) {
        if (fa[k] == fb[k]) continue;
        last_digit = k >= 13 && k <= 15 && std::abs(std::stod(fa[k]) - std::stod(fb[k])) < 1.5e-6;
      }
      EXPECT_TRUE(last_digit) << "line " << i + 1 << ":\n  ours " << a[i] << "\n  ref  " << b[i];
      c.last_digit += last_digit;
    }
  }
  return c;
}

TrackRequest release_run(const fs::path& data, const fs::path& out, bool ego, std::vector<std::string> classes) {
  TrackRequest r;
  for (const std::string& c : classes)
    r.detections.push_back(data / fmt::format("kitti/detection/pointrcnn_{}_val", c));
  r.out = out;
  r.preset = "kitti-2022";
  r.seqmap = data / "kitti/seqmap_val.txt";
  r.compat = "ab3dmot-2022";
  if (ego) {
    r.oxts = data / "kitti/oxts/training";
    r.calib = data / "kitti/calib/training";
  }
  return r;
}

TEST(Reference2022, WithoutEgoMotionTheReleasesCarTracksFileForFile) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  (void)run_tracking(release_run(data, dir.path(), false, {"Car"}));
  const Compared c = compare_with(dir.path(), data / "reference/ab3dmot_2022_car_val_noego/data");
  EXPECT_EQ(c.last_digit, 0u);
  EXPECT_EQ(c.lines, 14201u);
}

TEST(Reference2022, WithItsOxtsTheReleasesCarTracksToTheLastDigit) {
  // Every line the release wrote, with the same IDs and values; four of its 14,220 lines differ by one in the
  // sixth decimal of a coordinate: each value lies within 1e-9 m of a rounding boundary (0001 frame 80 x is
  // 3.07502549995 here), under the last bit of the Mercator northing the poses start from (about 5.4e6 m,
  // whose ulp is 9e-10 m) in the release's maths library. More would be a defect.
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  (void)run_tracking(release_run(data, dir.path(), true, {"Car"}));
  const Compared c = compare_with(dir.path(), data / "reference/ab3dmot_2022_car_val_ego/data");
  EXPECT_LE(c.last_digit, 4u);
  EXPECT_EQ(c.lines, 14220u);
}

TEST(Reference2022, ItsPublishedTableComesOutOfTheCompatEvaluation) {
  // The release's README table (KITTI val, PointRCNN, 3D IoU 0.25, its evaluation), every class.
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  (void)run_tracking(release_run(data, dir.path(), true, {"Car", "Pedestrian", "Cyclist"}));
  struct Row {
    const char* cls;
    double samota, mota, motp;
    int ids, frag, fp, fn;
  };
  eval::EvalOptions o;
  o.compat = eval::Compat::kAb3dmot2020;
  const auto seqs = read_eval_folders(data / "kitti/label_02", dir.path() / "data",
                                      io::read_seqmap((data / "kitti/seqmap_val.txt").string()));
  for (const Row& row :
       {Row{"car", 93.34, 86.47, 79.40, 0, 15, 368, 766}, Row{"pedestrian", 82.73, 73.86, 67.58, 4, 62, 589, 1965},
        Row{"cyclist", 93.78, 84.79, 77.23, 1, 3, 114, 90}}) {
    SCOPED_TRACE(row.cls);
    const eval::ClassResult r = eval::evaluate_class(seqs, eval::eval_class(row.cls), o);
    EXPECT_NEAR(100 * r.sAMOTA, row.samota, 0.005);
    EXPECT_NEAR(100 * r.best.MOTA, row.mota, 0.005);
    EXPECT_NEAR(100 * r.best.MOTP, row.motp, 0.005);
    EXPECT_EQ(r.best.IDS, row.ids);
    EXPECT_EQ(r.best.FRAG, row.frag);
    EXPECT_EQ(r.best.FP, row.fp);
    EXPECT_EQ(r.best.FN, row.fn);
  }
}

TEST(Reference2022, PoseFilesAndUnknownModesAreRefused) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  TrackRequest r = release_run(data, dir.path(), false, {"Car"});
  r.poses = dir.path();
  EXPECT_THROW((void)run_tracking(r), std::invalid_argument);
  r.poses.reset();
  r.compat = "ab3dmot-2020";
  EXPECT_THROW((void)run_tracking(r), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir.path() / "data"));
}

}  // namespace
}  // namespace mot3d
