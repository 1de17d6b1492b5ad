#pragma once
/// \file
/// `mot3d paper`: the KITTI val experiments of the AB3DMOT paper (Weng et al., "3D Multi-Object Tracking: A
/// Baseline and New Evaluation Metrics", IROS 2020) rerun by mot3d, each cell beside the paper's figure:
/// Table I (Car at 3D IoU 0.25 / 0.5 / 0.7), Table II (Pedestrian and Cyclist at 0.25 / 0.5) and the
/// ablation Table IV (Car at 0.25), all with preset kitti-paper, evaluated as the paper's code evaluates
/// (compat ab3dmot-2020).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace mot3d {

struct PaperRequest {
  /// A KITTI root as AB3DMOT lays it out: detection/pointrcnn_{Car,Pedestrian,Cyclist}_val/<seq>.txt,
  /// label_02/<seq>.txt and seqmap_val.txt (the shared data's kitti/ folder).
  std::filesystem::path kitti;
  int threads = 1;  ///< rows tracked and evaluated side by side
};

/// One figure: mot3d's, and the paper's where the paper prints one.
struct PaperCell {
  double mot3d = 0.0;
  std::optional<double> paper;
  /// The paper prints a figure its own code does not give (the reference implementation run with the
  /// same settings gives mot3d's): a difference here is the paper's, not mot3d's.
  bool paper_differs_from_code = false;
  /// Both figures known and different as printed (two decimals for percentages, counts exactly).
  [[nodiscard]] bool differs(bool is_count) const;
};

struct PaperRow {
  std::string label;    ///< "3D IoU 0.25", "(d) no orientation correction", ...
  std::string setting;  ///< what mot3d ran: the class, the threshold, the config fields changed
  std::vector<PaperCell> cells;
};

struct PaperTable {
  std::string title;
  std::vector<std::string> columns;  ///< the paper's: sAMOTA AMOTA AMOTP MOTA (MOTP IDS FRAG (FP FN))
  std::vector<PaperRow> rows;
  std::vector<std::string> notes;  ///< rows left out and why
  /// Columns holding counts (IDS, FRAG, FP, FN) rather than percentages.
  [[nodiscard]] bool is_count(std::size_t column) const;
};

struct PaperResult {
  std::vector<PaperTable> tables;
  double seconds = 0.0;
  /// Cells whose figures differ where the paper's code gives the paper's figure: a regression in mot3d.
  [[nodiscard]] int unexpected_differences() const;
};

/// Tracks and evaluates every row. io::ParseError for missing or bad files, std::invalid_argument for
/// threads < 1.
[[nodiscard]] PaperResult run_paper(const PaperRequest& request);

/// The three tables as text: per row mot3d's figures, then the paper's ("-" where the paper prints none),
/// "*" after each mot3d figure that differs from the paper's, and a legend.
[[nodiscard]] std::string format_paper(const PaperResult& result);

}  // namespace mot3d
