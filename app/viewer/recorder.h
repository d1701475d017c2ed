#pragma once
// Screenshots and movies of the viewer window: the default framebuffer is read back
// after the UI is drawn (discs + UI, what the user sees) and written as PNG, or piped as
// raw RGBA to ffmpeg like `decm movie`. Owned by the viewer; UI thread only (it calls GL
// in the window's context).
#include <memory>
#include <string>
#include <vector>

#include "render/movie.h"

namespace decm::app {

// Reads the bound framebuffer's w x h pixels, rows top first (GL's are bottom-up).
std::vector<unsigned char> read_window_rgba_top_down(int w, int h);

// One movie being recorded: render::MoviePipe (the pipeline of `decm movie`: raw RGBA to
// ffmpeg, H.264 yuv420p) fed the window's frames at a fixed size.
class MovieRecorder {
 public:
  MovieRecorder() = default;
  ~MovieRecorder();  // stops (and waits for ffmpeg) if still recording
  MovieRecorder(const MovieRecorder&) = delete;
  MovieRecorder& operator=(const MovieRecorder&) = delete;

  // Starts ffmpeg for frames of w x h (rounded down to even) at fps. False on failure.
  bool start(const std::string& path, int w, int h, int fps);
  // Appends the bound framebuffer's lower-left w x h pixels.
  // False if the pipe broke (the recording is then stopped).
  bool add_frame();
  // Closes the pipe; true if ffmpeg exited 0. `message()` says what happened.
  bool stop();
  bool recording() const { return pipe_ != nullptr; }
  int width() const { return w_; }
  int height() const { return h_; }
  long frames() const { return frames_; }
  const std::string& path() const { return path_; }
  const std::string& message() const { return message_; }

 private:
  std::unique_ptr<render::MoviePipe> pipe_;
  int w_ = 0, h_ = 0;
  long frames_ = 0;
  std::string path_, message_;
};

}  // namespace decm::app
