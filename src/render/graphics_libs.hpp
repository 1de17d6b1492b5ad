#pragma once
// cairo and libpng, loaded when the first picture is drawn (internal to render and report).
//
// mot3d draws with cairo and writes PNG with libpng, but most runs draw nothing: linked at start, the two
// and the 17 libraries cairo brings (X11, fontconfig, freetype, pixman, ...) were mapped and relocated by
// every command, 1.6 ms of a 70 ms `mot3d track`. Their functions are found with dlopen on first use
// instead; a system without them fails then, with the package to install, rather than at start.

#include <cairo.h>
#include <png.h>

namespace mot3d::render::gfx {

// The functions used, each called here as gfx::name with the library's own signature.
// clang-format off
#define MOT3D_CAIRO_FUNCTIONS(X) \
  X(cairo_arc) \
  X(cairo_close_path) \
  X(cairo_create) \
  X(cairo_destroy) \
  X(cairo_fill) \
  X(cairo_fill_preserve) \
  X(cairo_get_source) \
  X(cairo_image_surface_create) \
  X(cairo_image_surface_create_from_png) \
  X(cairo_image_surface_get_data) \
  X(cairo_image_surface_get_format) \
  X(cairo_image_surface_get_height) \
  X(cairo_image_surface_get_stride) \
  X(cairo_image_surface_get_width) \
  X(cairo_line_to) \
  X(cairo_move_to) \
  X(cairo_new_sub_path) \
  X(cairo_paint) \
  X(cairo_pattern_set_filter) \
  X(cairo_rectangle) \
  X(cairo_restore) \
  X(cairo_rotate) \
  X(cairo_save) \
  X(cairo_scale) \
  X(cairo_select_font_face) \
  X(cairo_set_dash) \
  X(cairo_set_font_size) \
  X(cairo_set_line_cap) \
  X(cairo_set_line_join) \
  X(cairo_set_line_width) \
  X(cairo_set_source_rgb) \
  X(cairo_set_source_rgba) \
  X(cairo_set_source_surface) \
  X(cairo_show_text) \
  X(cairo_status_to_string) \
  X(cairo_stroke) \
  X(cairo_surface_destroy) \
  X(cairo_surface_flush) \
  X(cairo_surface_status) \
  X(cairo_surface_write_to_png_stream) \
  X(cairo_text_extents) \
  X(cairo_translate)
#define MOT3D_PNG_FUNCTIONS(X) \
  X(png_create_info_struct) \
  X(png_create_write_struct) \
  X(png_destroy_write_struct) \
  X(png_get_io_ptr) \
  X(png_set_longjmp_fn) \
  X(png_set_IHDR) \
  X(png_set_bgr) \
  X(png_set_compression_level) \
  X(png_set_filler) \
  X(png_set_filter) \
  X(png_set_write_fn) \
  X(png_write_end) \
  X(png_write_info) \
  X(png_write_row)
// clang-format on

/// Pointers to the functions above, each of its declared type.
struct Functions {
#define MOT3D_GFX_POINTER(f) decltype(&::f) f = nullptr;
  MOT3D_CAIRO_FUNCTIONS(MOT3D_GFX_POINTER)
  MOT3D_PNG_FUNCTIONS(MOT3D_GFX_POINTER)
#undef MOT3D_GFX_POINTER
};

/// The functions, the libraries loaded on the first call (thread-safe). Throws std::runtime_error naming the
/// library or function that could not be loaded.
[[nodiscard]] const Functions& functions();

// gfx::cairo_move_to(cr, x, y) and so on: the loaded function, called with the arguments as given.
#define MOT3D_GFX_CALL(f)                                                                   \
  template <typename... Args>                                                               \
  inline auto f(Args&&... args)->decltype((*Functions{}.f)(static_cast<Args&&>(args)...)) { \
    return functions().f(static_cast<Args&&>(args)...);                                     \
  }
MOT3D_CAIRO_FUNCTIONS(MOT3D_GFX_CALL)
MOT3D_PNG_FUNCTIONS(MOT3D_GFX_CALL)
#undef MOT3D_GFX_CALL

}  // namespace mot3d::render::gfx
