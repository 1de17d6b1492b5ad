#include "mot3d/render/video.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/format.h>

extern char** environ;

namespace mot3d::render {

namespace fs = std::filesystem;

std::optional<fs::path> find_ffmpeg() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return std::nullopt;
  std::string_view rest(path);
  while (true) {
    const std::size_t colon = rest.find(':');
    const fs::path candidate = fs::path(rest.substr(0, colon)) / "ffmpeg";
    if (!candidate.parent_path().empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    if (colon == std::string_view::npos) return std::nullopt;
    rest.remove_prefix(colon + 1);
  }
}

void encode_video(const fs::path& ffmpeg, const fs::path& dir, int first, int fps, const fs::path& out) {
  const fs::path tmp = out.parent_path() / fmt::format(".{}.part.mp4", out.filename().string());
  const fs::path log = fmt::format("{}.log", out.string());
  std::vector<std::string> args = {ffmpeg.string(),
                                   "-nostdin",
                                   "-y",
                                   "-loglevel",
                                   "error",
                                   "-framerate",
                                   std::to_string(fps),
                                   "-start_number",
                                   std::to_string(first),
                                   "-i",
                                   (dir / "%06d.png").string(),
                                   "-vf",
                                   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                   "-c:v",
                                   "libx264",
                                   "-preset",
                                   "veryfast",
                                   "-pix_fmt",
                                   "yuv420p",
                                   "-movflags",
                                   "+faststart",
                                   tmp.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, ffmpeg.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (spawned != 0) throw std::runtime_error(fmt::format("cannot run {}: error {}", ffmpeg.string(), spawned));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(fmt::format("cannot wait for {}", ffmpeg.string()));
  }
  std::error_code ec;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("ffmpeg could not encode {} (see {})", out.string(), log.string()));
  }
  fs::rename(tmp, out, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot write {}: {}", out.string(), ec.message()));
  fs::remove(log, ec);  // nothing worth keeping when it succeeded
}

}  // namespace mot3d::render
