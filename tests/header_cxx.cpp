// The public header compiles as C++ (and links from C++): built and run by make test.
#include <raysift.h>

#include <cstdio>

int main()
{
    rs_options o;
    rs_options_default(&o);
    rs_mesh m = { nullptr, 0, nullptr, 0 };
    rs_scene *s = nullptr;
    if (rs_scene_create(&m, nullptr, &s) != RS_OK) return 1;
    rs_scene_destroy(s);
    std::printf("ok 1 - include/raysift.h compiles and links as C++ (%s)\n1..1\n", rs_status_string(RS_OK));
    return (o.width == 4 || o.width == 8 || o.width == 16) && o.kernel == RS_KERNEL_WIDE ? 0 : 1;
}
