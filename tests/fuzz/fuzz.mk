# libFuzzer targets (clang, Debian's clang-14 and libclang-rt-14-dev): the glTF and OBJ loaders, the
# ray/hit file readers, and every kernel fed arbitrary ray bits. Built without OpenMP (its
# pragmas then run sequentially) and with ASan + UBSan. `make fuzz` runs each target for
# FUZZ_SECONDS, starting from seeds made at run time, and first replays every input kept
# in tests/fuzz/regress/TARGET/ (inputs that once crashed: regression tests); JOBS targets
# at a time.
FUZZ_CC      ?= clang-14
FUZZ_CXX     ?= clang++-14
FUZZ_SECONDS ?= 60
FUZZ_DIR     := build-fuzz
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined
# The library and the driver objects the targets need come from the Makefile's own rules
# and source lists, made again into $(FUZZ_DIR) with clang, no OpenMP, -O1 and the
# sanitizers (clang's warnings differ from GCC's, so they are not errors here).
# Line tables only: the sanitizers' reports name files and lines, and clang compiles the
# kernels a fifth faster than with full -g (wide.c at W = 16 with counters: 8.5 -> 6.6 s).
FUZZ_VARS    := BUILD=$(FUZZ_DIR) CC=$(FUZZ_CC) CXX=$(FUZZ_CXX) OPT=-O1 OPENMP= DEBUG=-gline-tables-only \
                WARN="-Wall -Wextra -Wno-unknown-pragmas -Wno-unknown-warning-option" \
                SAN="$(FUZZ_SAN) -fsanitize=fuzzer-no-link"
FUZZ_TARGETS := fuzz_gltf fuzz_obj fuzz_rayfile fuzz_kernels
FUZZ_DOBJ    := $(patsubst driver/%.c,$(FUZZ_DIR)/drv/%.o,driver/scene_data.c driver/scene_proc.c driver/rayfile.c) \
                $(FUZZ_DIR)/drv/scene_gltf.o $(FUZZ_DIR)/drv/scene_obj.o

.PHONY: fuzz-objects
fuzz-objects:
	@$(MAKE) --no-print-directory -j$(JOBS) $(FUZZ_VARS) $(FUZZ_DIR)/libraysift.a $(FUZZ_DOBJ)
$(FUZZ_DIR)/%: tests/fuzz/%.c fuzz-objects
	$(FUZZ_CXX) $(DEPFLAGS) -g -O1 -march=$(ARCH) -Wall -Wextra $(FUZZ_SAN) -fsanitize=fuzzer -x c -std=c11 \
	  -D_GNU_SOURCE -Iinclude -Idriver $< -x none $(FUZZ_DIR)/libraysift.a $(FUZZ_DOBJ) -ltinygltf -ltinyobjloader -lm -lpthread -o $@

.PHONY: fuzz fuzz-deps
fuzz-deps:
	@sh tools/deps.sh fuzz
fuzz: fuzz-deps
	@$(MAKE) --no-print-directory -j$(JOBS) all
	@$(MAKE) --no-print-directory $(FUZZ_TARGETS:%=$(FUZZ_DIR)/%)
	@FUZZ_JOBS=$(JOBS) sh tests/fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(BUILD)/raysift $(FUZZ_TARGETS)
