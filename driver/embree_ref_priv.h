/* The Embree scene behind an embree_ref, shared by the validated path (embree_ref.c) and
 * the timed yardstick (embree_plain.c). Private to those two files. */
#ifndef RS_EMBREE_REF_PRIV_H
#define RS_EMBREE_REF_PRIV_H

#include <embree3/rtcore.h>

struct embree_ref {
    long long bytes; /* Embree's allocations, from its memory monitor (first member: see below) */
    RTCDevice device;
    RTCScene scene;
    double build_seconds;
    int record_any;
};

#endif /* RS_EMBREE_REF_PRIV_H */
