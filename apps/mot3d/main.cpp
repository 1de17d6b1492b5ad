// mot3d: 3D multi-object tracking and evaluation from the command line.

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/io/parse_error.hpp"

namespace {

/// Prints an error on stderr without throwing (fmt::print throws when a stream cannot be written).
void print_error(const char* what) { std::fprintf(stderr, "mot3d: error: %s\n", what); }

/// Flushes stdout and reports a write error (a full disk, a closed pipe): output that did not arrive is a
/// failure, not a success.
int finish(int code) {
  if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0) {
    print_error("cannot write to standard output");
    return code == 0 ? 1 : code;
  }
  return code;
}

/// A run allocates and frees blocks of megabytes over and over (a sequence's detections and rows, a sort's
/// buffer). By default glibc maps each such block afresh and unmaps it on free, so the same memory is
/// page-faulted and zeroed again and again. Blocks up to glibc's largest mmap threshold (32 MB) are served
/// from the heap instead, where freed memory is reused: a validation-sized Waymo run takes 116,700 page
/// faults instead of 311,600 and about a second less system time, for a higher peak (471 MB against 411;
/// a 150-scene nuScenes evaluation on two threads 180 MB against 160). Up to as much free memory at the
/// heap's top is kept rather than given back: `mot3d track` frees each KITTI sequence's detections and rows
/// before the next is read, and the next would fault the given-back pages in again (KITTI val Car: 1,670
/// faults instead of 4,210). The library leaves malloc alone.
void keep_freed_memory() noexcept {
  constexpr int kBlock = 32 * 1024 * 1024;
  (void)mallopt(M_MMAP_THRESHOLD, kBlock);
  (void)mallopt(M_TRIM_THRESHOLD, kBlock);
}

/// The heap's next 16 MB, grown at once and kept (below the trim threshold), in transparent huge pages
/// where the system offers them on request (`madvise` in /sys/kernel/mm/transparent_hugepage/enabled):
/// the first touch of each 2 MB takes one fault instead of 512, and the rows, detections and buffers of a
/// whole KITTI run fit in it (KITTI val Car: 731 page faults instead of 1,692, 2 ms less, a peak 1.7 MB
/// higher for the huge pages' untouched parts). Untouched memory costs nothing; where huge pages are off,
/// the advice is ignored. What glibc's tunable glibc.malloc.hugetlb=1 does, for the heap's first part
/// only, without an environment variable. (The library leaves memory alone; worker threads' arenas are
/// glibc's as ever.)
void huge_pages_for_the_heap() noexcept {
  constexpr std::size_t kReserve = 16u << 20, kHuge = 2u << 20;
  auto* const before = static_cast<char*>(sbrk(0));
  void* volatile reserve = std::malloc(kReserve);  // volatile: a malloc freed at once would be elided
  std::free(reserve);
  auto* const after = static_cast<char*>(sbrk(0));
  const std::uintptr_t lo = (reinterpret_cast<std::uintptr_t>(before) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t hi = reinterpret_cast<std::uintptr_t>(after) & ~(kHuge - 1);
  if (before != reinterpret_cast<char*>(-1) && hi > lo)
    (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mot3d;
  keep_freed_memory();
  huge_pages_for_the_heap();
  CLI::App app{"mot3d: real-time 3D multi-object tracking (AB3DMOT) and 3D MOT evaluation", "mot3d"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mot3d 0.1.0");
  const cli::Action track = cli::add_track_command(app);
  const cli::Action simulate = cli::add_simulate_command(app);
  const cli::Action demo = cli::add_demo_command(app);
  const cli::Action presets = cli::add_presets_command(app);
  const cli::Action evaluate = cli::add_eval_command(app);
  const cli::Action render = cli::add_render_command(app);
  const cli::Action tune = cli::add_tune_command(app);
  const cli::Action paper = cli::add_paper_command(app);
  const cli::Action convert = cli::add_convert_command(app);
  if (argc > 1 && argv[1][0] != '-') {  // CLI11 would only say that a subcommand is required
    std::string known;
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known += fmt::format("{}{}", known.empty() ? "" : ", ", sub->get_name());
      found = found || sub->get_name() == argv[1];
    }
    if (!found) {
      print_error(fmt::format("unknown subcommand \"{}\" (known: {}; see mot3d --help)", argv[1], known).c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return finish(code == 0 ? 0 : 2);
  }
  try {
    if (app.got_subcommand("track")) return finish(track());
    if (app.got_subcommand("simulate")) return finish(simulate());
    if (app.got_subcommand("demo")) return finish(demo());
    if (app.got_subcommand("presets")) return finish(presets());
    if (app.got_subcommand("eval")) return finish(evaluate());
    if (app.got_subcommand("render")) return finish(render());
    if (app.got_subcommand("tune")) return finish(tune());
    if (app.got_subcommand("paper")) return finish(paper());
    if (app.got_subcommand("convert")) return finish(convert());
  } catch (const io::ParseError& e) {
    print_error(e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    print_error(e.what());
    return 2;
  } catch (const std::exception& e) {  // a failed write (stdout included: fmt::print throws) or another failure
    print_error(e.what());
    return 1;
  }
  return 2;
}
