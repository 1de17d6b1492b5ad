#include "mot3d/pipeline/tune.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/track/config_fields.hpp"
#include "tune_data.hpp"

namespace mot3d {
namespace {

using detail::TuneData;

/// The objective of `s`: the mix by `weight`, or with a baseline the margin over it on the worse figure.
double objective_of(const TuneScore& s, double weight, const std::optional<TuneScore>& baseline) {
  const double v = baseline ? std::min(s.primary - baseline->primary, s.hota - baseline->hota)
                            : weight * s.primary + (1.0 - weight) * s.hota;
  return std::isfinite(v) ? v : -std::numeric_limits<double>::infinity();
}

/// `data`'s figures with `configs` (one a sequence, or one for all) and the objective's value.
template <typename Configs>
TuneScore score_of(const TuneData& data,
                   const Configs& configs,
                   double weight,
                   const std::optional<TuneScore>& baseline = std::nullopt) {
  TuneScore s = data.score(configs);
  s.objective = objective_of(s, weight, baseline);
  return s;
}

std::string describe(const TrackerConfig& c, const std::vector<TuneParameter>& params) {
  std::string out;
  for (const TuneParameter& p : params) {
    out += fmt::format("{}{}={}", out.empty() ? "" : " ", p.field, config_field_text(c, p.field));
  }
  return out;
}

/// One class's search on one subset.
class Search {
 public:
  /// `baseline`: the class's config in TuneRequest::baseline, or null.
  Search(const TuneRequest& r,
         const ClassConfig& base,
         const TuneData& data,
         std::string primary,
         std::string label,
         const ClassConfig* baseline)
      : r_(r), base_(base), data_(data), primary_(std::move(primary)), label_(std::move(label)) {
    if (baseline != nullptr) {
      reference_ = score_of(data_, *baseline, r_.primary_weight);
      if (r_.progress) {
        r_.progress(fmt::format("{} baseline {}: {} {:.2f} HOTA {:.2f}", label_, *r_.baseline, primary_,
                                reference_->primary, reference_->hota));
      }
    }
  }

  TunedClass run() {
    TrackerConfig best = base_.config;
    const auto t0 = std::chrono::steady_clock::now();
    TuneScore best_score = evaluate({best})[0];
    if (r_.search == TuneSearch::kGrid) {
      if (r_.progress) {
        // What the search will cost, from the base configuration's time, before the grid starts.
        const double each = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::size_t n = 1;
        for (const TuneParameter& p : r_.parameters) n *= p.values.size();
        r_.progress(fmt::format("{}: the grid's {} configurations take about {:.0f} s ({:.3f} s each, {} thread{})",
                                label_, n, each * static_cast<double>(n) / r_.threads, each, r_.threads,
                                r_.threads == 1 ? "" : "s"));
      }
      std::vector<TrackerConfig> grid{base_.config};
      for (const TuneParameter& p : r_.parameters) {
        std::vector<TrackerConfig> next;
        for (const TrackerConfig& c : grid) {
          for (const std::string& v : p.values) {
            TrackerConfig k = c;
            (void)set_config_field(k, p.field, v);  // checked by parse_tune_parameter
            next.push_back(k);
          }
        }
        grid = std::move(next);
      }
      const std::vector<TuneScore> scores = evaluate(grid);
      for (std::size_t i = 0; i < grid.size(); ++i) {
        if (scores[i].objective > best_score.objective) {
          best = grid[i];
          best_score = scores[i];
        }
      }
    } else {
      for (int round = 0; round < r_.rounds; ++round) {
        bool changed = false;
        for (const TuneParameter& p : r_.parameters) {
          std::vector<TrackerConfig> candidates;
          for (const std::string& v : p.values) {
            TrackerConfig k = best;
            (void)set_config_field(k, p.field, v);
            candidates.push_back(k);
          }
          const std::vector<TuneScore> scores = evaluate(candidates);
          for (std::size_t i = 0; i < candidates.size(); ++i) {
            if (scores[i].objective > best_score.objective) {  // strictly better: ties keep the current
              best = candidates[i];
              best_score = scores[i];
              changed = true;
            }
          }
        }
        if (!changed) break;
      }
    }
    if (!std::isfinite(best_score.objective) && r_.progress) {
      r_.progress(
          fmt::format("{}: no configuration has a defined objective (no ground truth of the class in these "
                      "sequences?); the base config is kept",
                      label_));
    }
    TunedClass out;
    out.name = base_.object_class.name;
    out.config = best;
    for (const TuneParameter& p : r_.parameters) out.chosen.emplace_back(p.field, config_field_text(best, p.field));
    out.score = best_score;
    out.baseline = reference_;
    return out;
  }

  std::int64_t evaluations() const noexcept { return static_cast<std::int64_t>(cache_.size()); }

 private:
  /// Scores of `configs` (cached ones looked up, the others evaluated side by side).
  std::vector<TuneScore> evaluate(const std::vector<TrackerConfig>& configs) {
    std::vector<std::string> keys(configs.size());
    std::vector<std::size_t> todo;
    std::map<std::string, std::size_t> first_of;
    for (std::size_t i = 0; i < configs.size(); ++i) {
      keys[i] = describe(configs[i], r_.parameters);
      if (!cache_.contains(keys[i]) && first_of.emplace(keys[i], i).second) todo.push_back(i);
    }
    std::vector<TuneScore> fresh(todo.size());
    std::vector<std::string> problems(todo.size());
    detail::parallel_for(order(todo.size()), r_.threads, [&] {
      return [&](std::size_t k) {
        ClassConfig cc = base_;
        cc.config = configs[todo[k]];
        try {
          validate(cc.config);
        } catch (const std::invalid_argument& e) {
          problems[k] = e.what();
          fresh[k].objective = -std::numeric_limits<double>::infinity();
          return;
        }
        fresh[k] = score_of(data_, cc, r_.primary_weight, reference_);
      };
    });
    for (std::size_t k = 0; k < todo.size(); ++k) {
      cache_[keys[todo[k]]] = fresh[k];
      if (r_.progress) {
        const TuneScore& s = fresh[k];
        r_.progress(problems[k].empty()
                        ? fmt::format("{} #{}: {}  {} {:.2f} HOTA {:.2f} -> {:.3f}", label_, cache_.size(),
                                      keys[todo[k]], primary_, s.primary, s.hota, s.objective)
                        : fmt::format("{} #{}: {}  skipped: {}", label_, cache_.size(), keys[todo[k]], problems[k]));
      }
    }
    std::vector<TuneScore> out(configs.size());
    for (std::size_t i = 0; i < configs.size(); ++i) out[i] = cache_.at(keys[i]);
    return out;
  }

  static std::vector<std::size_t> order(std::size_t n) {
    std::vector<std::size_t> o(n);
    for (std::size_t i = 0; i < n; ++i) o[i] = i;
    return o;
  }

  const TuneRequest& r_;
  const ClassConfig& base_;
  const TuneData& data_;
  std::string primary_;  // the primary figure's name
  std::string label_;
  std::optional<TuneScore> reference_;  // the baseline's figures on data_
  std::map<std::string, TuneScore> cache_;
};

/// Each class's config in the baseline preset, in the order of `classes` (empty without a baseline).
std::vector<ClassConfig> baseline_classes(const TuneRequest& r,
                                          const Preset& preset,
                                          const std::vector<ClassConfig>& classes) {
  if (!r.baseline) return {};
  const Preset b = resolve_preset(*r.baseline, std::nullopt);
  if (b.dataset->name != preset.dataset->name) {
    throw std::invalid_argument(fmt::format("the baseline preset {} is for {}, the tuned configs for {}", *r.baseline,
                                            b.dataset->name, preset.dataset->name));
  }
  std::vector<ClassConfig> out;
  for (const ClassConfig& c : classes) {
    const ClassConfig* k = b.find(c.object_class.name);
    if (k == nullptr) {
      throw std::invalid_argument(
          fmt::format("the baseline preset {} has no config for {}", *r.baseline, c.object_class.name));
    }
    out.push_back(*k);
  }
  return out;
}

void check(const TuneRequest& r) {
  if (r.parameters.empty()) throw std::invalid_argument("nothing to tune: give at least one parameter");
  if (r.folds != 1 && r.folds != 2) throw std::invalid_argument(fmt::format("folds must be 1 or 2, got {}", r.folds));
  if (r.threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", r.threads));
  if (r.rounds < 1) throw std::invalid_argument(fmt::format("rounds must be at least 1, got {}", r.rounds));
  if (!(r.primary_weight >= 0.0 && r.primary_weight <= 1.0)) {
    throw std::invalid_argument(fmt::format("the primary figure's weight must be in [0, 1], got {}", r.primary_weight));
  }
  if (r.search == TuneSearch::kGrid) {
    // The grid's size from the value counts, before a configuration is built (saturating: 10^9 is refused
    // at once, not after filling memory).
    std::int64_t size = 1;
    std::string counts;
    for (const TuneParameter& p : r.parameters) {
      const auto n = static_cast<std::int64_t>(p.values.size());
      size = size > kMaxGridConfigurations * kMaxGridConfigurations ? size : size * n;
      counts += fmt::format("{}{} ({})", counts.empty() ? "" : " x ", n, p.field);
    }
    if (size > kMaxGridConfigurations) {
      throw std::invalid_argument(fmt::format(
          "the grid has {} = {}{} configurations, more than the {} a grid search takes a class: use fewer values, "
          "or --search coordinate",
          counts, size > kMaxGridConfigurations * kMaxGridConfigurations ? "over " : "",
          std::min(size, kMaxGridConfigurations * kMaxGridConfigurations), kMaxGridConfigurations));
    }
  }
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (r.parameters[k].field == r.parameters[i].field) {
        throw std::invalid_argument(fmt::format("parameter {} is given twice", r.parameters[i].field));
      }
    }
  }
}

std::string yaml_value(std::string text) {
  if (text == "-inf") return "-.inf";
  if (text == "inf") return ".inf";
  return text;
}

}  // namespace

TuneParameter parse_tune_parameter(std::string_view text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == text.size()) {
    throw std::invalid_argument(fmt::format("a parameter is field=v1,v2,... (got \"{}\")", text));
  }
  TuneParameter p;
  p.field = std::string(text.substr(0, eq));
  if (find_config_field(p.field) == nullptr) throw std::invalid_argument(fmt::format("unknown field \"{}\"", p.field));
  std::string_view rest = text.substr(eq + 1);
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view v = rest.substr(0, comma);
    TrackerConfig probe;
    if (const std::string e = set_config_field(probe, p.field, v); !e.empty()) throw std::invalid_argument(e);
    p.values.emplace_back(v);
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return p;
}

std::string TuneResult::yaml(const std::string& comment) const {
  std::string out;
  for (std::size_t start = 0; start < comment.size();) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    out += fmt::format("# {}\n", comment.substr(start, end - start));
    start = end + 1;
  }
  out += fmt::format("dataset: {}\nclasses:\n", dataset);
  for (const TunedClass& c : classes) {
    out += fmt::format("  {}:\n", c.name);
    bool noise = false;
    for (const ConfigField& f : config_fields()) {
      std::string_view name = f.name;
      const bool in_noise = name.starts_with("noise.");
      if (in_noise && !noise) {
        out += "    noise:\n";
        noise = true;
      }
      if (in_noise) name.remove_prefix(6);
      out += fmt::format("{}{}: {}\n", in_noise ? "      " : "    ", name,
                         yaml_value(config_field_text(c.config, f.name)));
    }
  }
  return out;
}

TuneResult run_tuning(const TuneRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  check(r);
  const bool waymo = r.format == TuneFormat::kWaymo;
  const Preset preset =
      waymo ? resolve_dataset_preset(r.preset, r.config, waymo_dataset(), "waymo", "the Waymo Open Dataset")
            : resolve_preset(r.preset, r.config);
  if (!waymo && preset.dataset->name == waymo_dataset().name) {
    throw std::invalid_argument(
        fmt::format("the preset or config is for {}: tune it on Waymo data (--format waymo)", preset.dataset->name));
  }
  const std::vector<ClassConfig> classes = select_classes(preset, r.classes);
  const std::vector<ClassConfig> baselines = baseline_classes(r, preset, classes);  // refused before any reading
  const std::unique_ptr<TuneData> all = waymo ? detail::waymo_tune_data(r) : detail::kitti_tune_data(r, preset);
  const auto baseline_of = [&](std::size_t c) { return baselines.empty() ? nullptr : &baselines[c]; };
  TuneResult result;
  result.dataset = preset.dataset->name;
  result.primary = waymo ? "MOTA/L2" : "sAMOTA";
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const ClassConfig& cc = classes[c];
    Search whole(r, cc, *all, result.primary, fmt::format("{} all", cc.object_class.name), baseline_of(c));
    result.classes.push_back(whole.run());
    result.evaluations += whole.evaluations();
  }
  if (r.folds == 2) {
    const std::unique_ptr<TuneData> halves[2] = {all->pick(0, 2), all->pick(1, 2)};
    for (int f = 0; f < 2; ++f) {
      TuneFold fold;
      fold.tuned_on = halves[f]->names();
      fold.reported_on = halves[1 - f]->names();
      for (std::size_t c = 0; c < classes.size(); ++c) {
        const ClassConfig& cc = classes[c];
        Search s(r, cc, *halves[f], result.primary, fmt::format("{} fold {}", cc.object_class.name, f + 1),
                 baseline_of(c));
        fold.classes.push_back(s.run());
        result.evaluations += s.evaluations();
      }
      result.folds.push_back(std::move(fold));
    }
    // Out of fold: each half tracked with the other half's parameters, every sequence evaluated together.
    for (std::size_t c = 0; c < classes.size(); ++c) {
      ClassConfig tuned[2] = {classes[c], classes[c]};
      for (int f = 0; f < 2; ++f) tuned[f].config = result.folds[static_cast<std::size_t>(1 - f)].classes[c].config;
      const std::size_t n = all->names().size();
      std::vector<const ClassConfig*> config_of(n);
      for (std::size_t i = 0; i < n; ++i) config_of[i] = &tuned[i % 2];  // the 1st, 3rd, ... are fold 1's half
      const std::optional<TuneScore> reference = result.classes[c].baseline;
      result.out_of_fold.push_back(score_of(*all, config_of, r.primary_weight, reference));
      if (reference) result.baseline.push_back(*reference);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace mot3d
