#pragma once
// Who built this program: written into summary.json and config.toml so that a run says
// which program made it. The definitions are generated at build time
// (cmake/build_info.cmake). Any thread.
namespace decm::app {
const char* program_version();     // the project's VERSION in CMakeLists.txt
const char* program_commit();      // `git describe --always --dirty`, or "unknown" outside git
const char* program_build_type();  // CMAKE_BUILD_TYPE (Release by default)
}  // namespace decm::app
