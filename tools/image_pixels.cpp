// Prints an image's pixels as raw float32 (OpenImageIO): two images with the same pixels
// give the same bytes, whatever their headers hold (an EXR's capture date, say).
// tools/same_records.sh builds it to compare renders bit for bit.
// usage: image_pixels IMAGE > RAW
#include <OpenImageIO/imageio.h>
#include <cstdio>
#include <vector>

int main(int argc, char **argv)
{
    if (argc != 2) { std::fprintf(stderr, "usage: image_pixels IMAGE\n"); return 2; }
    auto in = OIIO::ImageInput::open(argv[1]);
    if (!in) { std::fprintf(stderr, "image_pixels: %s: cannot read\n", argv[1]); return 2; }
    const OIIO::ImageSpec &spec = in->spec();
    std::vector<float> px((size_t)spec.width * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) {
        std::fprintf(stderr, "image_pixels: %s: cannot read the pixels\n", argv[1]);
        return 2;
    }
    std::printf("%d %d %d\n", spec.width, spec.height, spec.nchannels);
    std::fwrite(px.data(), sizeof(float), px.size(), stdout);
    return 0;
}
