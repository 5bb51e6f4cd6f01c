# raysift: SIMD ray stream tracing. `make test` and `make bench` install what they need.
ARCH    ?= native
OPT     ?= -O3
CC      ?= gcc
CXX     ?= g++
BUILD   ?= build
PREFIX  ?= /usr/local
DESTDIR ?=
SAN     ?=

# Parallel jobs of the builds the test and bench targets run (all cores by default).
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)

ifeq ($(CC),cc)
CC := gcc
endif

# snprintf truncation into fixed buffers is intended (bounded messages and paths).
WARN     := -Wall -Wextra -Werror -Wno-format-truncation
OPENMP  ?= -fopenmp
# -g without GCC's variable-tracking assignments: line tables and types as before, the same
# code (the objects' .text compared byte for byte), and half the compile time of the kernels
# (wide_packet.c at W = 16 with the counters: 11.6 -> 5.3 s at -O3, 10.1 -> 5.1 s at the
# sanitizers' -O1); only the locations of variables in optimised code get coarser. Clang
# (the fuzz build) has no such pass and no such flag.
DEBUG   ?= -g $(if $(findstring clang,$(CC)),,-fno-var-tracking-assignments)
BASEFLAGS := -march=$(ARCH) $(OPT) $(DEBUG) -fPIC $(OPENMP) $(SAN)
# Kernels: no FMA contraction, IEEE semantics (NaN and signed zero matter); see kernels/simd.h.
# -Wno-psabi: 32/64-byte vectors passed between static functions on targets without AVX
# only change an internal calling convention (the compiler splits them); nothing crosses the API.
# The library exports the public API only: everything is hidden but what include/raysift.h
# marks RS_API (tests/test_exports checks the shared library's dynamic symbols).
# -MMD -MP: each object depends on the headers it includes and on the build files
# (BUILD_FILES: a changed flag rebuilds), nothing else.
DEPFLAGS := -MMD -MP
BUILD_FILES := Makefile tests/fuzz/fuzz.mk
KFLAGS   := -std=c11 $(WARN) -Wno-psabi $(BASEFLAGS) $(DEPFLAGS) -fvisibility=hidden -ffp-contract=off -fno-math-errno -Iinclude -Ikernels
# Driver: no FMA contraction either (the SPMD shading loops must give the scalar twin's
# bits), and no errno from sqrt, so that loops calling it can be vectorised.
DFLAGS   := -std=c11 -D_GNU_SOURCE $(WARN) $(BASEFLAGS) $(DEPFLAGS) -ffp-contract=off -fno-math-errno -Iinclude -Idriver -Ioracle
# The driver's SPMD units (`#pragma omp simd` loops, checked vectorised by make
# test-simd): -fno-trapping-math lets GCC turn a choice between two computed values into a
# vector select (under -ftrapping-math it keeps a branch around any floating-point
# operation, which might trap, and the loop stays scalar). It changes no value: the
# operations and their order are the same; only the exception flags raised may differ.
SPMD_SRC   := driver/shade.c driver/raygen.c
SPMD_FLAGS := -fno-trapping-math
CXXFLAGS := -std=c++17 $(WARN) $(BASEFLAGS) $(DEPFLAGS) -Iinclude -Idriver
LDLIBS   := -lembree3 -ltinygltf -ltinyobjloader -lOpenImageIO -lOpenImageIO_Util -lstdc++ -lm -fopenmp $(SAN)
LDLIBS_CLI := -lembree3 -ltinygltf -ltinyobjloader -lstdc++ -lm -ldl -fopenmp $(SAN)

LIB_SRC    := kernels/api.c kernels/api_all.c kernels/big_alloc.c kernels/share.c kernels/scene.c kernels/scene_trees.c kernels/bvh/build.c kernels/bvh/occlusion.c kernels/bvh/wide.c
# Width-generic kernel sources, each compiled once per width into suffixed symbols
# (rs_wide_closest_w16 ...) and once more per width with the counters (..._w16s, see
# kernels/stats.h); the list of kernels and widths is RS_KERNEL_LIST in kernels/kernels.h.
KERNEL_W1  := kernels/trace/scalar.c
# compiled once at W = 1 without a counting twin (rs_trace_all's walk)
KERNEL_W1_ONLY := kernels/trace/all.c
KERNEL_SIMD := kernels/trace/stream.c kernels/trace/packet.c kernels/trace/wide.c kernels/trace/wide_packet.c
# compiled once per width without a counting twin: the all-hits walks over the wide tree
# (one ray at a time, and stream filtering)
# and the filter primitive the tests call, and the two forms of one node's filter the bench
# compares (vector extensions, omp simd alone)
CHECK_SIMD := kernels/trace/all_wide.c kernels/trace/all_stream.c kernels/trace/filter_check.c kernels/trace/filter_omp.c kernels/trace/frustum_check.c
WIDTHS     := 4 8 16
LIB_OBJ    := $(LIB_SRC:kernels/%.c=$(BUILD)/lib/%.o) \
              $(KERNEL_W1:kernels/%.c=$(BUILD)/lib/%_w1.o) $(KERNEL_W1:kernels/%.c=$(BUILD)/lib/%_w1s.o) \
              $(KERNEL_W1_ONLY:kernels/%.c=$(BUILD)/lib/%_w1.o) \
              $(foreach w,$(WIDTHS),$(KERNEL_SIMD:kernels/%.c=$(BUILD)/lib/%_w$(w).o) \
                 $(KERNEL_SIMD:kernels/%.c=$(BUILD)/lib/%_w$(w)s.o) $(CHECK_SIMD:kernels/%.c=$(BUILD)/lib/%_w$(w).o))

DRV_C      := $(filter-out driver/main.c,$(wildcard driver/*.c))
DRV_CXX    := $(wildcard driver/*.cpp)
DRV_ALL    := $(DRV_C:driver/%.c=$(BUILD)/drv/%.o) $(DRV_CXX:driver/%.cpp=$(BUILD)/drv/%.o)
# the tests and the bench link OpenImageIO's adapter in; the raysift and raysift-mpi
# commands load it as a module when they write an image (driver/image_module.c), so that
# their other commands start without OpenImageIO's 250-odd shared libraries
DRV_OBJ    := $(filter-out $(BUILD)/drv/image_module.o,$(DRV_ALL))
DRV_CLI    := $(filter-out $(BUILD)/drv/image_oiio.o,$(DRV_ALL))
IMAGE_MOD  := $(BUILD)/libraysift-image.so

TEST_SRC   := $(wildcard tests/test_*.c)
TEST_BIN   := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TEST_SUP   := $(filter-out $(TEST_SRC),$(wildcard tests/*.c))
TEST_SUP_OBJ := $(TEST_SUP:tests/%.c=$(BUILD)/tests/%.o)
# the double-precision oracle and the hard cases: used by the tests and the bench
ORACLE_SRC := $(wildcard oracle/*.c)
ORACLE_OBJ := $(ORACLE_SRC:oracle/%.c=$(BUILD)/oracle/%.o)

BENCH_SRC  := bench/timing.c bench/scene_pick.c
BENCH_BIN  := $(BUILD)/bench/rsbench-throughput $(BUILD)/bench/rsbench-efficiency $(BUILD)/bench/rsbench-shading $(BUILD)/bench/rsbench-filter \
              $(BUILD)/bench/rsbench-error $(BUILD)/bench/rsbench-scaling $(BUILD)/bench/rsbench-memory

# raysift-mpi (driver/mpi/, docs/distributed.md): the driver's objects with an MPI main,
# built with Open MPI's compiler wrapper where it is installed (make test and make bench
# install it); the plain raysift has no MPI dependency.
MPICC   ?= mpicc
MPI_SRC := $(wildcard driver/mpi/*.c)
MPI_OBJ := $(MPI_SRC:driver/mpi/%.c=$(BUILD)/mpi/%.o)
HAVE_MPI := $(shell command -v $(MPICC) >/dev/null 2>&1 && echo 1)
MPI_BIN := $(if $(HAVE_MPI),$(BUILD)/raysift-mpi)

.PHONY: all deps check test test-unit test-python test-mpi test-simd test-asan test-portable bench install clean help
.SECONDARY:
EXTRA_TEST := $(BUILD)/tests/example_embed $(BUILD)/tests/header_cxx
all: $(BUILD)/libraysift.a $(BUILD)/libraysift.so $(BUILD)/raysift $(MPI_BIN) $(TEST_BIN) $(EXTRA_TEST) $(BENCH_BIN)

help:
	@echo "make            build libraysift.{a,so}, raysift and the tests into $(BUILD)/"
	@echo "make check      the fast inner loop: install missing packages, build, run the test suite with smaller workloads"
	@echo "make test       install missing packages, build, run all tests (incl. ASan/UBSan)"
	@echo "make bench      install missing packages, build, run the benchmark (QUICK=1: reduced)"
	@echo "make test-python  the Python package's tests and trimesh's ray tests, in $(VENV)"
	@echo "make test-mpi   raysift-mpi (render, trace, faults) against raysift, 1-3 ranks"
	@echo "make test-simd  every omp simd loop vectorised (GCC's report), at 4, 8, 16 lanes"
	@echo "make fuzz       libFuzzer targets (glTF, ray files, kernels), FUZZ_SECONDS each (default 60)"
	@echo "make install    PREFIX=$(PREFIX) DESTDIR=...: header, libraries, raysift.pc, raysift"
	@echo "variables: ARCH=$(ARCH) OPT=$(OPT) CC=$(CC) BUILD=$(BUILD)"

deps:
	@sh tools/deps.sh

# W = 16 objects ask for 512-bit code: with -march=native on recent Intel cores GCC prefers
# 256-bit vectors and splits the 16-lane operations (measured: the stream kernel at W = 16
# ran at half speed, 3.5 against 6.9 Mrays/s on conference diffuse rays, one thread).
# Where the target has no 512-bit vectors (AVX-512F), GCC emulates the 16-lane vectors
# (each comparison of two 64-byte vectors becomes 16 scalar ones; W = 16 runs 6-20x slower
# than W = 8 there): those kernels serve the tests and a caller who asks for them, and the
# bench does not time them, so -O3 builds them at -O2 there. Measured on the 2-core VM:
# the main build 132 -> 76 s (wide.c at W = 16: 16.0 -> 4.9 s), test_kernels 2-7 s slower
# (it traces a quarter of its rays at emulated W = 16). Same answers: no fast-math, no FMA
# contraction, the same IEEE operations in the same order (records compared byte for byte).
HAVE_512 := $(shell $(CC) -march=$(ARCH) -dM -E - </dev/null 2>/dev/null | grep -c '__AVX512F__')
KFLAGS_W16 := -mprefer-vector-width=512 $(if $(filter 0,$(HAVE_512)),$(if $(filter -O3,$(OPT)),-O2))
define width_rules
$(BUILD)/lib/%_w$(1).o: kernels/%.c $(BUILD_FILES)
	@mkdir -p $$(@D)
	$$(CC) $$(KFLAGS) $$(KFLAGS_W$(1)) -DRS_W=$(1) -c $$< -o $$@
$(BUILD)/lib/%_w$(1)s.o: kernels/%.c $(BUILD_FILES)
	@mkdir -p $$(@D)
	$$(CC) $$(KFLAGS) $$(KFLAGS_W$(1)) -DRS_W=$(1) -DRS_STATS -c $$< -o $$@
endef
$(foreach w,1 $(WIDTHS),$(eval $(call width_rules,$(w))))
$(BUILD)/lib/%.o: kernels/%.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CC) $(KFLAGS) -c $< -o $@
$(BUILD)/drv/%.o: driver/%.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) $(if $(filter $<,$(SPMD_SRC)),$(SPMD_FLAGS)) -c $< -o $@
$(BUILD)/drv/%.o: driver/%.cpp $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) -c $< -o $@
$(BUILD)/mpi/%.o: driver/mpi/%.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(MPICC) $(DFLAGS) -c $< -o $@
$(BUILD)/raysift-mpi: $(MPI_OBJ) $(DRV_CLI) $(BUILD)/libraysift.a | $(IMAGE_MOD)
	$(MPICC) -o $@ $(MPI_OBJ) $(DRV_CLI) $(BUILD)/libraysift.a $(LDLIBS_CLI) -lpthread
$(BUILD)/tests/%.o: tests/%.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) -Itests -Ikernels -c $< -o $@
$(BUILD)/oracle/%.o: oracle/%.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) -Ikernels -c $< -o $@

$(BUILD)/libraysift.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^
$(BUILD)/libraysift.so: $(LIB_OBJ)
	$(CC) -shared -fopenmp $(SAN) -Wl,-soname,libraysift.so.0 -o $@ $^ -lm
$(BUILD)/raysift: $(BUILD)/drv/main.o $(DRV_CLI) $(BUILD)/libraysift.a | $(IMAGE_MOD)
	$(CC) -o $@ $(BUILD)/drv/main.o $(DRV_CLI) $(BUILD)/libraysift.a $(LDLIBS_CLI)
$(IMAGE_MOD): $(BUILD)/drv/image_oiio.o
	$(CXX) -shared $(SAN) -o $@ $< -lOpenImageIO -lOpenImageIO_Util
$(BUILD)/drv/main.o: driver/main.c $(BUILD_FILES)
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) -c $< -o $@
$(BUILD)/tests/test_%: tests/test_%.c $(BUILD_FILES) $(TEST_SUP_OBJ) $(ORACLE_OBJ) $(DRV_OBJ) $(BUILD)/libraysift.a
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) -Itests -Ikernels -o $@ $< $(TEST_SUP_OBJ) $(ORACLE_OBJ) $(DRV_OBJ) $(BUILD)/libraysift.a $(LDLIBS)

# test_nomem makes the library's allocations fail: its calls of malloc, realloc and calloc
# go to the test's wrappers (the archive's objects are linked into the program)
$(BUILD)/tests/test_nomem: LDLIBS += -Wl,--wrap=malloc -Wl,--wrap=realloc -Wl,--wrap=calloc
$(BUILD)/bench/rsbench-%: bench/%.c $(BUILD_FILES) $(BENCH_SRC) $(ORACLE_OBJ) $(DRV_OBJ) $(BUILD)/libraysift.a
	@mkdir -p $(@D)
	$(CC) $(DFLAGS) -Ibench -o $@ $< $(BENCH_SRC) $(ORACLE_OBJ) $(DRV_OBJ) $(BUILD)/libraysift.a $(LDLIBS)

# The embedding example (only the public header and the library) and a C++ build of the header.
$(BUILD)/tests/example_embed: examples/embed.c $(BUILD)/libraysift.a
	@mkdir -p $(@D)
	$(CC) -std=c11 $(WARN) $(BASEFLAGS) $(DEPFLAGS) -Iinclude -o $@ $< $(BUILD)/libraysift.a -lm
$(BUILD)/tests/header_cxx: tests/header_cxx.cpp $(BUILD)/libraysift.a
	@mkdir -p $(@D)
	$(CXX) -std=c++11 $(WARN) -pedantic $(BASEFLAGS) $(DEPFLAGS) -Iinclude -o $@ $< $(BUILD)/libraysift.a -lm

# The test suite: unit and agreement tests through prove (TAP; the test programs run
# JOBS at a time, each in its own temporary directory), then the same suite's fast subset
# under AddressSanitizer + UndefinedBehaviorSanitizer.
test: deps
	@$(MAKE) --no-print-directory -j$(JOBS) all
	@$(MAKE) --no-print-directory test-unit
	@$(MAKE) --no-print-directory test-mpi
	@$(MAKE) --no-print-directory test-simd
	@$(MAKE) --no-print-directory test-python
	@$(MAKE) --no-print-directory test-portable
	@$(MAKE) --no-print-directory bench QUICK=1
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=$(TEST_FUZZ_SECONDS)
	@$(MAKE) --no-print-directory test-asan

# make test fuzzes each target this long (make fuzz alone: FUZZ_SECONDS, default 60).
TEST_FUZZ_SECONDS ?= 15

# Widths the target cannot run natively still build and run: a baseline x86-64 build (no
# AVX: 8- and 16-lane vectors are split by the compiler, compaction takes the portable path),
# at -O1: its tests check answers, never speed, and it compiles a quarter faster than -O2.
PORTABLE_TESTS := test_filter_stats test_scalar test_kernels test_frustum
test-portable:
	@$(MAKE) --no-print-directory -j$(JOBS) BUILD=build-portable ARCH=x86-64 OPT=-O1 $(PORTABLE_TESTS:%=build-portable/tests/%) build-portable/raysift
	RAYSIFT_FAST=1 RAYSIFT=$(abspath build-portable/raysift) prove --exec '' $(PORTABLE_TESTS:%=build-portable/tests/%)

test-unit: all
	RAYSIFT=$(abspath $(BUILD)/raysift) prove -j$(JOBS) --exec '' $(TEST_BIN) $(BUILD)/tests/header_cxx
	$(BUILD)/tests/example_embed

# The Python package (python/): installed the README's way into a venv the Makefile makes
# (packages from PyPI, tools/pyenv.sh), its pytest suite (answers bit for bit the C
# library's, against brute force and exact parity), then trimesh's own ray tests with its
# intersector swapped in (python/trimesh_suite).
VENV := $(BUILD)/venv
test-python: $(BUILD)/libraysift.so $(BUILD)/raysift
	@sh tools/pyenv.sh $(VENV)
	@$(VENV)/bin/python -m pip install -q --disable-pip-version-check ./python
	cd python/tests && RAYSIFT=$(abspath $(BUILD)/raysift) $(abspath $(VENV))/bin/python -m pytest -q -p no:cacheprovider .
	$(VENV)/bin/python python/trimesh_suite/run.py $(BUILD)/trimesh-sdist

# raysift-mpi against raysift, byte for byte, with 1-3 ranks oversubscribing the cores, and
# its fault cases (tests/mpi/test_mpi.sh).
test-mpi: $(BUILD)/raysift $(BUILD)/raysift-mpi
	prove --exec sh tests/mpi/test_mpi.sh :: $(BUILD)

# Every `#pragma omp simd` loop of the driver's SPMD units (and of the kernels' omp simd
# filter, at W = 4, 8, 16, and of their stream set-up from strided arrays) vectorised, with the build's flags for this machine and for
# 4-, 8- and 16-lane targets (baseline x86-64: SSE2;
# x86-64-v3: AVX2; x86-64-v4 with 512-bit vectors preferred), from GCC's vectorisation
# report (tools/simd_check.py); then the check's own test: a marked loop that cannot be
# vectorised must make it fail.
KFLAGS_CHECK := -std=c11 $(WARN) -Wno-psabi -O3 -fopenmp -ffp-contract=off -fno-math-errno -Iinclude -Ikernels
SIMD_CHECK_FLAGS := -std=c11 -D_GNU_SOURCE $(WARN) -O3 -fopenmp -ffp-contract=off -fno-math-errno $(SPMD_FLAGS) -Iinclude -Idriver
test-simd:
	@for a in "$(ARCH)" x86-64 x86-64-v3 "x86-64-v4 -mprefer-vector-width=512"; do \
	  python3 tools/simd_check.py $(CC) $(SIMD_CHECK_FLAGS) -march=$$a -- $(SPMD_SRC) || exit 1; done
	@for w in 4 8 16; do for a in "$(ARCH)" x86-64; do \
	  python3 tools/simd_check.py $(CC) $(KFLAGS_CHECK) -march=$$a -DRS_W=$$w -- kernels/trace/filter_omp.c || exit 1; done; done
	@for a in "$(ARCH)" x86-64; do \
	  python3 tools/simd_check.py $(CC) $(KFLAGS_CHECK) -march=$$a -- kernels/api.c=kernels/ray_source.h || exit 1; done
	@python3 tools/simd_check.py --expect-fail $(CC) $(SIMD_CHECK_FLAGS) -march=$(ARCH) -- tests/simd/not_vectorizable.c
	@echo "test-simd: the check fails on a marked loop left scalar (tests/simd/not_vectorizable.c), as it must"

# The fast inner loop: no sanitizers, fuzzers or bench; the test suite with its smaller
# workloads (RAYSIFT_FAST, as under the sanitizers). Missing packages are installed first,
# as by test and bench (quiet when present): a fresh clone's first `make check` builds.
check: deps
	@$(MAKE) --no-print-directory -j$(JOBS) all
	RAYSIFT_FAST=1 RAYSIFT=$(abspath $(BUILD)/raysift) prove --exec '' $(TEST_BIN) $(BUILD)/tests/header_cxx
	$(BUILD)/tests/example_embed

test-asan:
	@$(MAKE) --no-print-directory -j$(JOBS) BUILD=build-asan OPT=-O1 SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
	  build-asan/raysift build-asan/libraysift.so $(TEST_BIN:$(BUILD)/%=build-asan/%)
	RAYSIFT_FAST=1 ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  RAYSIFT=$(abspath build-asan/raysift) prove -j$(JOBS) --exec '' $(TEST_BIN:$(BUILD)/%=build-asan/%)

bench:
	@sh tools/deps.sh
	@$(MAKE) --no-print-directory -j$(JOBS) all
	@sh bench/run.sh $(BUILD) $(if $(QUICK),quick,full)

include tests/fuzz/fuzz.mk

install: $(BUILD)/libraysift.a $(BUILD)/libraysift.so $(BUILD)/raysift $(IMAGE_MOD)
	install -d $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/raysift/scenes
	install -m 644 include/raysift.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 $(BUILD)/libraysift.a $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/libraysift.so $(DESTDIR)$(PREFIX)/lib/libraysift.so.0
	ln -sf libraysift.so.0 $(DESTDIR)$(PREFIX)/lib/libraysift.so
	install -m 755 $(BUILD)/raysift $(DESTDIR)$(PREFIX)/bin/
	install -d $(DESTDIR)$(PREFIX)/lib/raysift
	install -m 755 $(IMAGE_MOD) $(DESTDIR)$(PREFIX)/lib/raysift/
	install -m 644 scenes/*.scene $(DESTDIR)$(PREFIX)/share/raysift/scenes/
	sed -e 's|@PREFIX@|$(PREFIX)|g' -e 's|@VERSION@|$(shell sed -n 's/^#define RAYSIFT_VERSION "\(.*\)"/\1/p' include/raysift.h)|' \
	  tools/raysift.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/raysift.pc

clean:
	rm -rf build build-asan build-portable build-fuzz

# the headers each object and program was built from (-MMD -MP)
-include $(shell find $(BUILD) $(FUZZ_DIR) -name '*.d' 2>/dev/null)
