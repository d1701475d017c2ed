#pragma once
// MoviePipe: RGBA frames (rows top first) piped to an `ffmpeg` child process that writes
// an H.264, yuv420p MP4 (plays in browsers). Owned by one thread; frames in order.
#include <string>
#include <vector>

namespace decm::render {

class MoviePipe {
 public:
  // Starts ffmpeg (DECM_FFMPEG, else `ffmpeg` on PATH). Throws std::runtime_error if it is
  // not found or cannot start, or if w or h is odd (yuv420p needs even sizes).
  MoviePipe(const std::string& mp4_path, int w, int h, int fps);
  ~MoviePipe();  // finishes quietly if finish() was not called
  MoviePipe(const MoviePipe&) = delete;
  MoviePipe& operator=(const MoviePipe&) = delete;

  void add(const std::vector<unsigned char>& rgba_top_down);  // throws if ffmpeg went away
  // Closes the pipe and waits for ffmpeg; throws if it failed (exit status named).
  void finish();
  int frames() const { return frames_; }

  // The ffmpeg executable that would be used, or "" if there is none.
  static std::string find_ffmpeg();

 private:
  std::string path_;
  int w_, h_, frames_ = 0;
  int fd_ = -1;
  int pid_ = -1;
  void (*old_sigpipe_)(int) = nullptr;
};

}  // namespace decm::render
