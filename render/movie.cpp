#include "render/movie.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace decm::render {

std::string MoviePipe::find_ffmpeg() {
  if (const char* env = std::getenv("DECM_FFMPEG"); env && *env) return access(env, X_OK) == 0 ? env : "";
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  std::size_t a = 0;
  while (a <= p.size()) {
    const std::size_t b = std::min(p.find(':', a), p.size());
    const std::string cand = (b > a ? p.substr(a, b - a) : std::string(".")) + "/ffmpeg";
    struct stat st {};
    if (stat(cand.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(cand.c_str(), X_OK) == 0) return cand;
    a = b + 1;
  }
  return "";
}

MoviePipe::MoviePipe(const std::string& mp4_path, int w, int h, int fps) : path_(mp4_path), w_(w), h_(h) {
  if (w <= 0 || h <= 0 || w % 2 || h % 2)
    throw std::runtime_error("movie: size " + std::to_string(w) + "x" + std::to_string(h) +
                             " must be even in both directions (H.264 yuv420p)");
  if (fps <= 0) throw std::runtime_error("movie: frame rate must be positive");
  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty())
    throw std::runtime_error("movie: ffmpeg not found on PATH (install ffmpeg, or set DECM_FFMPEG to its path)");
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("movie: pipe: ") + std::strerror(errno));
  const std::string size = std::to_string(w) + "x" + std::to_string(h), rate = std::to_string(fps);
  // Rows arrive top first, so no vflip here.
  const char* argv[] = {ffmpeg.c_str(), "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt",
                        "rgba", "-s", size.c_str(), "-r", rate.c_str(), "-i", "-", "-an", "-c:v", "libx264",
                        "-preset", "medium", "-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart",
                        mp4_path.c_str(), nullptr};
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw std::runtime_error(std::string("movie: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    dup2(fds[0], 0);
    close(fds[0]);
    close(fds[1]);
    execv(ffmpeg.c_str(), const_cast<char* const*>(argv));
    _exit(127);
  }
  close(fds[0]);
  fd_ = fds[1];
  pid_ = pid;
  // A dead ffmpeg must surface as a write error, not kill us with SIGPIPE.
  old_sigpipe_ = std::signal(SIGPIPE, SIG_IGN);
}

void MoviePipe::add(const std::vector<unsigned char>& rgba) {
  if (fd_ < 0) throw std::runtime_error("movie: already finished");
  const std::size_t need = static_cast<std::size_t>(w_) * h_ * 4;
  if (rgba.size() != need) throw std::runtime_error("movie: frame has the wrong size");
  std::size_t done = 0;
  while (done < need) {
    const ssize_t k = write(fd_, rgba.data() + done, need - done);
    if (k < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      finish();  // throws with ffmpeg's status if it failed
      throw std::runtime_error("movie: writing to ffmpeg failed: " + why);
    }
    done += static_cast<std::size_t>(k);
  }
  ++frames_;
}

void MoviePipe::finish() {
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  if (pid_ > 0) {
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    std::signal(SIGPIPE, old_sigpipe_ ? old_sigpipe_ : SIG_DFL);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      const std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                                : "was killed by signal " + std::to_string(WTERMSIG(status));
      throw std::runtime_error("movie: ffmpeg " + how + " writing " + path_);
    }
  }
}

MoviePipe::~MoviePipe() {
  try {
    finish();
  } catch (...) {
  }
}

}  // namespace decm::render
