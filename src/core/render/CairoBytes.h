#pragma once
// Cairo surfaces written to memory instead of to a path, so every picture goes out through
// io::writeTextFile (safe for symlinks, devices and FIFOs) and can be part of an OutputSet.

#include <cairo.h>

#include <string>

namespace autowpt::render {

/// A cairo_write_func_t that appends to the std::string passed as `closure`.
inline cairo_status_t appendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

/// The PNG bytes of an image surface (empty if Cairo fails; check the returned status).
inline cairo_status_t pngBytes(cairo_surface_t* surface, std::string& bytes) {
  return cairo_surface_write_to_png_stream(surface, &appendToString, &bytes);
}

}  // namespace autowpt::render
