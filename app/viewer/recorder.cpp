#include "app/viewer/recorder.h"

#include <glad/gl.h>
#include <cstring>
#include <exception>

namespace decm::app {

std::vector<unsigned char> read_window_rgba_top_down(int w, int h) {
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  const std::size_t row = static_cast<std::size_t>(w) * 4;
  std::vector<unsigned char> tmp(row);
  for (int y = 0; y < h / 2; ++y) {
    unsigned char* a = px.data() + static_cast<std::size_t>(y) * row;
    unsigned char* b = px.data() + static_cast<std::size_t>(h - 1 - y) * row;
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
  // the window's alpha is whatever the UI left; a screenshot is opaque
  for (std::size_t i = 3; i < px.size(); i += 4) px[i] = 255;
  return px;
}

MovieRecorder::~MovieRecorder() {
  if (pipe_) stop();
}

bool MovieRecorder::start(const std::string& path, int w, int h, int fps) {
  if (pipe_) stop();
  w_ = w & ~1;
  h_ = h & ~1;
  frames_ = 0;
  path_ = path;
  try {
    pipe_ = std::make_unique<render::MoviePipe>(path, w_, h_, fps);
  } catch (const std::exception& e) {
    message_ = std::string("cannot start the movie: ") + e.what();
    return false;
  }
  message_ = "recording " + path + " (" + std::to_string(w_) + "x" + std::to_string(h_) + ")";
  return true;
}

bool MovieRecorder::add_frame() {
  if (!pipe_) return false;
  try {
    pipe_->add(read_window_rgba_top_down(w_, h_));
  } catch (const std::exception& e) {
    pipe_.reset();
    message_ = std::string("the movie stopped: ") + e.what();
    return false;
  }
  ++frames_;
  return true;
}

bool MovieRecorder::stop() {
  if (!pipe_) return false;
  bool ok = true;
  try {
    pipe_->finish();
    message_ = "wrote " + path_ + " (" + std::to_string(frames_) + " frames)";
  } catch (const std::exception& e) {
    ok = false;
    message_ = std::string("the movie failed: ") + e.what();
  }
  pipe_.reset();
  return ok;
}

}  // namespace decm::app
