// SPDX-License-Identifier: MIT
#include "render/png_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include <png.h>

#include "engine/io/outputs.h"

namespace bp2d::render {
namespace {

struct File {
  FILE* f;
  ~File() {
    if (f) std::fclose(f);
  }
};

void on_error(png_structp png, png_const_charp msg) {
  auto* what = static_cast<std::string*>(png_get_error_ptr(png));
  if (what) *what = msg;
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

// where the PNG bytes go, and the errno of the first write that failed
struct Sink {
  FILE* f = nullptr;
  int err = 0;
};
void on_write(png_structp png, png_bytep data, size_t n) {
  auto* s = static_cast<Sink*>(png_get_io_ptr(png));
  errno = 0;
  if (std::fwrite(data, 1, n, s->f) != n) {
    s->err = errno ? errno : EIO;
    png_error(png, "write");
  }
}
void on_flush(png_structp png) {
  auto* s = static_cast<Sink*>(png_get_io_ptr(png));
  errno = 0;
  if (std::fflush(s->f) != 0) {
    s->err = errno ? errno : EIO;
    png_error(png, "flush");
  }
}

}  // namespace

void write_png(const std::string& path, const Image& im) {
  // written whole to path.tmp, then renamed: a kill or a full disk never leaves a cut image
  // under its name, and a symbolic link at either name is replaced, never written through
  const std::string tmp = path + ".tmp";
  if (::unlink(tmp.c_str()) != 0 && errno != ENOENT) throw OutputError(tmp, errno);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw OutputError(path, errno);
  Sink sink{::fdopen(fd, "wb")};
  if (!sink.f) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw OutputError(path, err);
  }
  auto fail = [&](int err) {
    std::fclose(sink.f);
    ::unlink(tmp.c_str());
    throw OutputError(path, err ? err : EIO);
  };
  std::string what;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &what, on_error, on_warning);
  if (!png) fail(ENOMEM);
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(static_cast<size_t>(im.h));
  for (int j = 0; j < im.h; ++j) rows[j] = const_cast<png_bytep>(&im.px[static_cast<size_t>(j) * im.w * 3]);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    fail(sink.err);  // the errno of the write; libpng's message ("Write Error") has lost it
  }
  png_set_write_fn(png, &sink, on_write, on_flush);
  // zlib level 2 and no row filter: bp2d's pictures are flat colours, which deflate finds as
  // runs without a filter; level 6 with every filter tried per row cost 1.7x the encoding time
  // of a render for 2 % smaller files (docs/performance.md). Lossless either way: same pixels.
  png_set_compression_level(png, 2);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_IHDR(png, info, static_cast<png_uint_32>(im.w), static_cast<png_uint_32>(im.h), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  errno = 0;
  if (std::fflush(sink.f) != 0 || std::ferror(sink.f)) fail(errno);
  FILE* f = sink.f;
  sink.f = nullptr;
  errno = 0;
  if (std::fclose(f) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path, err ? err : EIO);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw OutputError(path, err);
  }
}

Image read_png(const std::string& path, PngInfo* out) {
  File file{std::fopen(path.c_str(), "rb")};
  if (!file.f) throw std::runtime_error("cannot read " + path);
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, file.f) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw std::runtime_error(path + " is not a PNG file");
  std::string what;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &what, on_error, on_warning);
  if (!png) throw std::runtime_error("libpng: out of memory reading " + path);
  png_infop info = png_create_info_struct(png);
  Image im;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw std::runtime_error("cannot read " + path + ": " + what);
  }
  png_init_io(png, file.f);
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  PngInfo pi;
  pi.width = static_cast<int>(png_get_image_width(png, info));
  pi.height = static_cast<int>(png_get_image_height(png, info));
  pi.channels = png_get_channels(png, info);
  pi.bit_depth = png_get_bit_depth(png, info);
  const int type = png_get_color_type(png, info);
  if (pi.bit_depth == 16) png_set_strip_16(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (type & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (pi.bit_depth < 8) png_set_packing(png);
  png_read_update_info(png, info);
  im = Image(pi.width, pi.height);
  rows.resize(static_cast<size_t>(pi.height));
  for (int j = 0; j < pi.height; ++j) rows[j] = &im.px[static_cast<size_t>(j) * pi.width * 3];
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  if (out) *out = pi;
  return im;
}

}  // namespace bp2d::render
