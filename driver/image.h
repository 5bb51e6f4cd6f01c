/* Image output through OpenImageIO (driver/image_oiio.cpp): EXR gets linear float RGB,
 * PNG (and any 8-bit format) gets sRGB-encoded, clamped values. Written to a temporary
 * file beside the target and renamed into place: a failed write leaves no partial file.
 * No time stamp is written (EXR's capDate is empty), so equal pixels are equal files. */
#ifndef RS_IMAGE_H
#define RS_IMAGE_H

#include <stddef.h>

/* 1 if OpenImageIO can write path's format (by extension: .exr, .png, ...). */
int image_format_ok(const char *path);

/* Writes w x h RGB float pixels (row-major, top row first). Returns 0, or -1 with a
   one-line reason naming the file in err. */
int image_write_rgb(const char *path, int w, int h, const float *rgb, char *err, size_t errlen);

#endif /* RS_IMAGE_H */
