#include "mot3d/pipeline/paper.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "kitti_subset.hpp"
#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/eval/evaluation.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/track/config_fields.hpp"
#include "mot3d/track/presets.hpp"

namespace mot3d {
namespace {

constexpr std::size_t kColumns = 9;  // sAMOTA AMOTA AMOTP MOTA MOTP IDS FRAG FP FN
constexpr std::size_t kFirstCount = 5;
enum Column : unsigned { kSAMOTA, kAMOTA, kAMOTP, kMOTA, kMOTP, kIDS, kFRAG, kFP, kFN };
constexpr unsigned bit(Column c) { return 1u << c; }

/// One row to run and the paper's figures for it.
struct RowSpec {
  const char* label;
  const char* class_name;
  double threshold;     ///< the evaluation's 3D IoU
  const char* changes;  ///< config fields changed from kitti-paper: "field=value,field=value"
  /// The paper's figures in its table's column order (PAPER_FIGURES.md), "-" for a column it does not print.
  const char* paper;
  /// Columns where the paper prints a figure its own code does not give (see PaperCell), as bit(Column).
  unsigned paper_differs = 0;
};

// The paper's figures, every cell of its Tables I, II and IV (../shared/docs/PAPER_FIGURES.md); Table II
// prints four columns. Every one equals what mot3d gives, and what the reference implementation gives with
// the same settings, but for three rows where the paper prints figures its code does not give:
// Pedestrian at 0.5 (sAMOTA 70.95 printed, 70.22 from the code, and its AMOTA, AMOTP and MOTA), (g)
// (FP 797 printed, 481 from the code, with the sAMOTA, AMOTA and MOTA that follow from it: its MOTA 82.17 is
// 85.94 with 316 more false positives) and (i) (sAMOTA 90.89 printed, 90.97). (d) is the orientation flip
// and the 2 pi unwrapping removed both (the flip alone gives sAMOTA 93.06).
const std::array<RowSpec, 3> kTableI{{
    {"3D IoU 0.25", "Car", 0.25, "", "93.28 45.43 77.41 86.24 78.43 0 15 - -"},
    {"3D IoU 0.5", "Car", 0.5, "", "90.38 42.79 75.65 84.02 78.97 0 51 - -"},
    {"3D IoU 0.7", "Car", 0.7, "", "69.81 27.26 67.00 57.06 82.43 0 157 - -"},
}};
const std::array<RowSpec, 4> kTableII{{
    {"Pedestrian, 3D IoU 0.25", "Pedestrian", 0.25, "", "75.85 31.04 55.53 70.90 - - - - -"},
    {"Pedestrian, 3D IoU 0.5", "Pedestrian", 0.5, "", "70.95 27.31 52.45 65.06 - - - - -",
     bit(kSAMOTA) | bit(kAMOTA) | bit(kAMOTP) | bit(kMOTA)},
    {"Cyclist, 3D IoU 0.25", "Cyclist", 0.25, "", "91.36 44.34 79.18 84.87 - - - - -"},
    {"Cyclist, 3D IoU 0.5", "Cyclist", 0.5, "", "89.27 42.39 77.56 79.82 - - - - -"},
}};
const std::array<RowSpec, 9> kTableIV{{
    {"(c) with angular velocity", "Car", 0.25, "angular_velocity=true", "93.29 45.44 77.40 86.16 78.39 0 16 365 795"},
    {"(d) no orientation correction", "Car", 0.25, "orientation_correction=false,yaw_unwrap=false",
     "92.87 45.04 76.73 85.62 76.93 0 50 418 787"},
    {"(e) IoU_min 0.1", "Car", 0.25, "threshold=0.1", "92.43 45.25 77.44 85.63 78.47 0 18 366 838"},
    {"(f) IoU_min 0.25", "Car", 0.25, "threshold=0.25", "86.70 40.05 73.85 79.91 79.03 19 34 342 1322"},
    {"(g) F_min 1", "Car", 0.25, "min_hits=1", "91.51 43.60 79.06 82.17 78.26 4 21 797 693",
     bit(kSAMOTA) | bit(kAMOTA) | bit(kMOTA) | bit(kFP)},
    {"(h) F_min 5", "Car", 0.25, "min_hits=5", "90.56 43.49 75.46 84.89 78.69 0 13 278 988"},
    {"(i) Age_max 1", "Car", 0.25, "max_age=1", "90.89 43.60 75.86 83.96 78.90 0 43 380 964", bit(kSAMOTA)},
    {"(j) Age_max 3", "Car", 0.25, "max_age=3", "91.26 44.48 77.17 84.75 78.21 0 13 503 775"},
    {"(k) the full system", "Car", 0.25, "", "93.28 45.43 77.41 86.24 78.43 0 15 365 788"},
}};

/// The row's paper figures: a number, or nullopt for "-". std::logic_error for a malformed table row.
std::array<std::optional<double>, kColumns> paper_figures(const RowSpec& spec) {
  std::array<std::optional<double>, kColumns> out;
  std::string_view rest = spec.paper;
  std::size_t c = 0;
  for (std::size_t start = rest.find_first_not_of(' '); start != std::string_view::npos;
       start = rest.find_first_not_of(' ')) {
    rest.remove_prefix(start);
    const std::string_view word = rest.substr(0, rest.find(' '));
    rest.remove_prefix(word.size());
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
    const bool number = ec == std::errc{} && ptr == word.data() + word.size();
    if (c == kColumns || (!number && word != "-")) break;
    if (number) out[c] = v;
    ++c;
  }
  if (c != kColumns || !rest.empty()) {
    throw std::logic_error(fmt::format("mot3d paper: row \"{}\": the figures \"{}\" are not {} numbers or -",
                                       spec.label, spec.paper, kColumns));
  }
  return out;
}

/// The class's kitti-paper settings with the row's changes.
ClassConfig config_of(const RowSpec& spec) {
  ClassConfig cc = *find_preset("kitti-paper")->find(spec.class_name);
  std::string_view rest = spec.changes;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const std::size_t eq = item.find('=');
    const std::string problem = set_config_field(cc.config, item.substr(0, eq), item.substr(eq + 1));
    if (!problem.empty()) throw std::logic_error(fmt::format("mot3d paper: row \"{}\": {}", spec.label, problem));
  }
  return cc;
}

std::string setting_of(const RowSpec& spec) {
  return fmt::format("{}, kitti-paper{}{}, 3D IoU {}", spec.class_name, *spec.changes ? " with " : "", spec.changes,
                     spec.threshold);
}

std::array<double, kColumns> figures_of(const eval::ClassResult& r) {
  const eval::ClearMetrics& b = r.best;
  const auto count = [](std::int64_t v) { return static_cast<double>(v); };
  return {100.0 * r.sAMOTA, 100.0 * r.AMOTA, 100.0 * r.AMOTP, 100.0 * b.MOTA, 100.0 * b.MOTP,
          count(b.IDS),     count(b.FRAG),   count(b.FP),     count(b.FN)};
}

}  // namespace

bool PaperCell::differs(bool is_count) const {
  if (!paper) return false;
  if (is_count) return std::llround(mot3d) != std::llround(*paper);
  return fmt::format("{:.2f}", mot3d) != fmt::format("{:.2f}", *paper);
}

bool PaperTable::is_count(std::size_t column) const { return column >= kFirstCount; }

int PaperResult::unexpected_differences() const {
  int n = 0;
  for (const PaperTable& t : tables) {
    for (const PaperRow& r : t.rows) {
      for (std::size_t c = 0; c < r.cells.size(); ++c) {
        n += r.cells[c].differs(t.is_count(c)) && !r.cells[c].paper_differs_from_code ? 1 : 0;
      }
    }
  }
  return n;
}

PaperResult run_paper(const PaperRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  if (request.threads < 1) throw std::invalid_argument("mot3d paper: threads must be at least 1");
  const std::filesystem::path& root = request.kitti;
  const std::vector<io::SeqmapEntry> seqmap = io::read_seqmap((root / "seqmap_val.txt").string());
  const Dataset& kitti = *find_preset("kitti-paper")->dataset;
  std::map<std::string, detail::KittiSubset> data;
  for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
    data.emplace(cls, detail::read_kitti_subset({root / "detection" / fmt::format("pointrcnn_{}_val", cls)}, kitti,
                                                root / "label_02", seqmap, request.threads));
  }

  struct Table {
    const char* title;
    std::span<const RowSpec> rows;
    std::size_t columns;
    std::vector<std::string> notes;
  };
  const std::vector<Table> tables{
      {"Table I: KITTI val, Car", kTableI, 7, {}},
      {"Table II: KITTI val, Pedestrian and Cyclist", kTableII, 4, {}},
      {"Table IV: ablation, KITTI val, Car, 3D IoU 0.25",
       kTableIV,
       kColumns,
       {"(a) (monocular detections) is left out: they are not in the data.",
        "(b) (a 2D Kalman filter) is left out: mot3d tracks in 3D only.",
        "(c), (e)-(j): the paper's changes to the state, IoU_min, F_min and Age_max as mot3d reads them; (k) is "
        "the full system, Table I's first row."}}};
  std::vector<const RowSpec*> specs;
  for (const Table& t : tables) {
    for (const RowSpec& s : t.rows) specs.push_back(&s);
  }
  // Rows that differ only in the evaluation's threshold share one run of the tracker (Table I's three and
  // Table IV's first row are one run; Table II's rows two per class).
  std::vector<std::string> runs;  // "class|changes", each once
  std::vector<std::size_t> run_of(specs.size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const std::string key = fmt::format("{}|{}", specs[i]->class_name, specs[i]->changes);
    const auto it = std::find(runs.begin(), runs.end(), key);
    run_of[i] = static_cast<std::size_t>(it - runs.begin());
    if (it == runs.end()) runs.push_back(key);
  }
  std::vector<std::vector<eval::EvalSequence>> tracked(runs.size());
  std::vector<std::size_t> first_spec(runs.size());
  for (std::size_t i = specs.size(); i-- > 0;) first_spec[run_of[i]] = i;
  const auto indices = [](std::size_t n) {
    std::vector<std::size_t> o(n);
    for (std::size_t i = 0; i < n; ++i) o[i] = i;
    return o;
  };
  detail::parallel_for(indices(runs.size()), request.threads, [&] {
    return [&](std::size_t r) {
      const RowSpec& spec = *specs[first_spec[r]];
      const detail::KittiSubset& subset = data.at(spec.class_name);
      tracked[r] = detail::with_tracks(subset.truth, detail::track_rows(config_of(spec), subset));
    };
  });
  std::vector<std::array<double, kColumns>> figures(specs.size());
  detail::parallel_for(indices(specs.size()), request.threads, [&] {
    return [&](std::size_t i) {
      const RowSpec& spec = *specs[i];
      eval::EvalOptions options;
      options.threshold = spec.threshold;
      options.compat = eval::Compat::kAb3dmot2020;
      figures[i] = figures_of(eval::evaluate_class(tracked[run_of[i]], eval::eval_class(spec.class_name), options));
    };
  });

  PaperResult result;
  std::size_t next = 0;
  for (const Table& t : tables) {
    PaperTable out;
    out.title = t.title;
    out.columns = {"sAMOTA", "AMOTA", "AMOTP", "MOTA", "MOTP", "IDS", "FRAG", "FP", "FN"};
    out.columns.resize(t.columns);
    out.notes = t.notes;
    for (const RowSpec& spec : t.rows) {
      const std::array<std::optional<double>, kColumns> paper = paper_figures(spec);
      PaperRow row;
      row.label = spec.label;
      row.setting = setting_of(spec);
      for (std::size_t c = 0; c < t.columns; ++c) {
        PaperCell cell;
        cell.mot3d = figures[next][c];
        cell.paper = paper[c];
        cell.paper_differs_from_code = (spec.paper_differs & (1u << c)) != 0;
        row.cells.push_back(cell);
      }
      out.rows.push_back(std::move(row));
      ++next;
    }
    result.tables.push_back(std::move(out));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

std::string format_paper(const PaperResult& result) {
  std::string out = fmt::format(
      "mot3d paper: the AB3DMOT paper's KITTI val experiments (Weng et al., IROS 2020), PointRCNN detections, "
      "preset kitti-paper, evaluated as the paper's code evaluates (--compat ab3dmot-2020); {:.1f} s\n",
      result.seconds);
  constexpr int kLabel = 32;
  for (const PaperTable& t : result.tables) {
    out += fmt::format("\n{}\n{:<{}}", t.title, "", kLabel + 7);
    for (const std::string& c : t.columns) out += fmt::format("{:>9}", c);
    out += '\n';
    for (const PaperRow& r : t.rows) {
      std::string mot3d = fmt::format("{:<{}}{:<7}", r.label, kLabel, "mot3d");
      std::string paper = fmt::format("{:<{}}{:<7}", "", kLabel, "paper");
      for (std::size_t c = 0; c < r.cells.size(); ++c) {
        const PaperCell& cell = r.cells[c];
        const bool count = t.is_count(c);
        const auto text = [&](double v) {
          return count ? fmt::format("{}", std::llround(v)) : fmt::format("{:.2f}", v);
        };
        mot3d += fmt::format("{:>8}{}", text(cell.mot3d), cell.differs(count) ? '*' : ' ');
        paper += fmt::format("{:>8} ", cell.paper ? text(*cell.paper) : "-");
      }
      out += mot3d + '\n' + paper + '\n';
    }
    for (const std::string& n : t.notes) out += n + '\n';
  }
  out +=
      "\n*: differs from the paper's figure. -: the paper prints no figure there.\n"
      "The marked cells of Pedestrian at 0.5, (g) and (i) are the paper's own: its code, run with the same "
      "settings, gives mot3d's figures.\n"
      "(d): the paper's figures are the orientation flip and the 2 pi unwrapping removed both; the flip alone "
      "gives sAMOTA 93.06.\n";
  if (const int n = result.unexpected_differences(); n > 0) {
    out += fmt::format("{} cell(s) differ where the paper's code gives the paper's figure.\n", n);
  }
  return out;
}

}  // namespace mot3d
