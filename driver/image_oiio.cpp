// Image writing through OpenImageIO 2.4 (Debian's libopenimageio-dev), a thin adapter
// with the C interface of image.h.
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>
#include <unistd.h>

extern "C" {
#include "image.h"
}

namespace {

std::string extension(const char *path)
{
    const char *dot = std::strrchr(path, '.');
    const char *slash = std::strrchr(path, '/');
    if (!dot || (slash && dot < slash)) return "";
    std::string e(dot + 1);
    for (char &c : e) c = (char)std::tolower((unsigned char)c);
    return e;
}

float srgb(float x)
{
    if (!(x > 0.0f)) return 0.0f;
    if (x >= 1.0f) return 1.0f;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

} // namespace

extern "C" int image_format_ok(const char *path)
{
    std::string e = extension(path);
    if (e.empty()) return 0;
    auto out = OIIO::ImageOutput::create(path);
    return out ? 1 : 0;
}

extern "C" int image_write_rgb(const char *path, int w, int h, const float *rgb, char *err, size_t errlen)
{
    try {
        auto out = OIIO::ImageOutput::create(path);
        if (!out) {
            std::snprintf(err, errlen, "%s: no image writer for this file type (use .exr or .png)", path);
            return -1;
        }
        bool linear = extension(path) == "exr" || extension(path) == "hdr";
        OIIO::ImageSpec spec(w, h, 3, linear ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
        if (extension(path) == "exr") spec.set_format(OIIO::TypeDesc::FLOAT);
        spec.attribute("oiio:ColorSpace", linear ? "Linear" : "sRGB");
        // no capture date (OpenImageIO stamps the time otherwise): the same render writes
        // the same bytes, from raysift or raysift-mpi, today or tomorrow
        spec.attribute("DateTime", "");
        std::vector<float> px((size_t)w * (size_t)h * 3);
        for (size_t i = 0; i < px.size(); i++) px[i] = linear ? rgb[i] : srgb(rgb[i]);
        std::string tmp = std::string(path) + ".tmp." + std::to_string((long)getpid());
        bool ok = out->open(tmp, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data());
        ok = out->close() && ok;
        if (!ok) {
            std::string e = out->geterror();
            for (char &c : e) if (c == '\n') c = ' ';
            std::remove(tmp.c_str());
            std::snprintf(err, errlen, "%s: cannot write image: %s", path, e.empty() ? "unknown error" : e.c_str());
            return -1;
        }
        if (std::rename(tmp.c_str(), path) != 0) {
            std::remove(tmp.c_str());
            std::snprintf(err, errlen, "%s: cannot write image (rename failed)", path);
            return -1;
        }
        return 0;
    } catch (const std::exception &x) {
        std::snprintf(err, errlen, "%s: cannot write image: %s", path, x.what());
    }
    return -1;
}
