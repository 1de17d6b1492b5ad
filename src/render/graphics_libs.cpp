#include "graphics_libs.hpp"

#include <dlfcn.h>

#include <stdexcept>

#include <fmt/format.h>

namespace mot3d::render::gfx {
namespace {

void* open_library(const char* name, const char* package) {
  void* handle = dlopen(name, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw std::runtime_error(fmt::format("drawing needs {} ({}; on Debian: apt-get install {})", name,
                                         why != nullptr ? why : "not found", package));
  }
  return handle;
}

template <typename Pointer>
void find(void* library, const char* library_name, const char* name, Pointer& out) {
  void* symbol = dlsym(library, name);
  if (symbol == nullptr) throw std::runtime_error(fmt::format("{} has no function {}", library_name, name));
  out = reinterpret_cast<Pointer>(symbol);
}

Functions load() {
  // Never closed: the functions serve until the process ends.
  void* const cairo = open_library("libcairo.so.2", "libcairo2");
  void* const png = open_library("libpng16.so.16", "libpng16-16");
  Functions f;
#define MOT3D_GFX_FIND_CAIRO(name) find(cairo, "libcairo.so.2", #name, f.name);
#define MOT3D_GFX_FIND_PNG(name) find(png, "libpng16.so.16", #name, f.name);
  MOT3D_CAIRO_FUNCTIONS(MOT3D_GFX_FIND_CAIRO)
  MOT3D_PNG_FUNCTIONS(MOT3D_GFX_FIND_PNG)
#undef MOT3D_GFX_FIND_CAIRO
#undef MOT3D_GFX_FIND_PNG
  return f;
}

}  // namespace

const Functions& functions() {
  static const Functions loaded = load();  // a failed load throws, and the next call tries again
  return loaded;
}

}  // namespace mot3d::render::gfx
