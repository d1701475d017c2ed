#include "render/headless.h"

#include <stdexcept>

namespace decm::render {

FrameWriter::FrameWriter(int width_px, int height_px)
    : ctx_(std::make_unique<OffscreenContext>(width_px, height_px)),
      renderer_(std::make_unique<Renderer>(ctx_->get_proc())) {}

FrameWriter::~FrameWriter() {
  ctx_->make_current();
  renderer_.reset();  // GL objects go while their context is current
}

const std::vector<unsigned char>& FrameWriter::render(const Frame& f, const DrawOptions& o, const View& v) {
  ctx_->make_current();
  renderer_->draw(f, v, o, width(), height());
  ctx_->read_rgba_top_down(pixels_);
  return pixels_;
}

const std::vector<unsigned char>& FrameWriter::render(const Frame& f, const DrawOptions& o, bool wedge_only) {
  return render(f, o, fit_view(f, width(), height(), wedge_only, o.ui_scale));
}

void FrameWriter::write(const Frame& f, const DrawOptions& o, bool wedge_only, const std::string& png_path) {
  const auto& rgba = render(f, o, wedge_only);
  if (!write_png(png_path, width(), height(), rgba)) throw std::runtime_error(png_path + ": cannot write PNG");
}

}  // namespace decm::render
