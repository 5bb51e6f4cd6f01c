# libFuzzer targets (clang, Debian's clang-14 and libclang-rt-14-dev): the glTF loader, the
# ray/hit file readers, and every kernel fed arbitrary ray bits. Built without OpenMP (its
# pragmas then run sequentially) and with ASan + UBSan. `make fuzz` runs each target for
# FUZZ_SECONDS, starting from seeds made at run time, and first replays every input kept
# in tests/fuzz/regress/TARGET/ (inputs that once crashed: regression tests).
FUZZ_CC      ?= clang-14
FUZZ_CXX     ?= clang++-14
FUZZ_SECONDS ?= 60
FUZZ_DIR     := build-fuzz
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_CFLAGS  := -g -O1 -march=$(ARCH) -Wall -Wextra -Wno-unknown-pragmas -Wno-psabi $(FUZZ_SAN) -fsanitize=fuzzer-no-link
# the library's own source lists (Makefile), so that a new kernel is fuzzed without edits here
FUZZ_TARGETS := fuzz_gltf fuzz_rayfile fuzz_kernels
FUZZ_DRV     := driver/scene_data.c driver/scene_proc.c driver/rayfile.c
FUZZ_KOBJ    := $(LIB_SRC:kernels/%.c=$(FUZZ_DIR)/lib/%.o) \
                $(KERNEL_W1:kernels/%.c=$(FUZZ_DIR)/lib/%_w1.o) $(KERNEL_W1:kernels/%.c=$(FUZZ_DIR)/lib/%_w1s.o) \
                $(foreach w,$(WIDTHS),$(KERNEL_SIMD:kernels/%.c=$(FUZZ_DIR)/lib/%_w$(w).o) \
                   $(KERNEL_SIMD:kernels/%.c=$(FUZZ_DIR)/lib/%_w$(w)s.o) $(CHECK_SIMD:kernels/%.c=$(FUZZ_DIR)/lib/%_w$(w).o))
FUZZ_DOBJ    := $(FUZZ_DRV:driver/%.c=$(FUZZ_DIR)/drv/%.o) $(FUZZ_DIR)/drv/scene_gltf.o

$(FUZZ_DIR)/lib/%.o: kernels/%.c $(HEADERS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 $(FUZZ_CFLAGS) -ffp-contract=off -Iinclude -Ikernels -c $< -o $@
define fuzz_width_rules
$(FUZZ_DIR)/lib/%_w$(1).o: kernels/%.c $(HEADERS)
	@mkdir -p $$(@D)
	$$(FUZZ_CC) -std=c11 $$(FUZZ_CFLAGS) -ffp-contract=off -Iinclude -Ikernels -DRS_W=$(1) -c $$< -o $$@
$(FUZZ_DIR)/lib/%_w$(1)s.o: kernels/%.c $(HEADERS)
	@mkdir -p $$(@D)
	$$(FUZZ_CC) -std=c11 $$(FUZZ_CFLAGS) -ffp-contract=off -Iinclude -Ikernels -DRS_W=$(1) -DRS_STATS -c $$< -o $$@
endef
$(foreach w,1 $(WIDTHS),$(eval $(call fuzz_width_rules,$(w))))
$(FUZZ_DIR)/drv/%.o: driver/%.c $(HEADERS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 -D_GNU_SOURCE $(FUZZ_CFLAGS) -Iinclude -Idriver -c $< -o $@
$(FUZZ_DIR)/drv/%.o: driver/%.cpp $(HEADERS)
	@mkdir -p $(@D)
	$(FUZZ_CXX) -std=c++17 $(FUZZ_CFLAGS) -Iinclude -Idriver -c $< -o $@
$(FUZZ_DIR)/%: tests/fuzz/%.c $(FUZZ_KOBJ) $(FUZZ_DOBJ)
	$(FUZZ_CXX) $(FUZZ_CFLAGS) -fsanitize=fuzzer -x c -std=c11 -D_GNU_SOURCE -Iinclude -Idriver $< -x none \
	  $(FUZZ_KOBJ) $(FUZZ_DOBJ) -ltinygltf -lm -lpthread -o $@

.PHONY: fuzz fuzz-deps
fuzz-deps:
	@sh tools/deps.sh fuzz
fuzz: fuzz-deps
	@$(MAKE) --no-print-directory all
	@$(MAKE) --no-print-directory $(FUZZ_TARGETS:%=$(FUZZ_DIR)/%)
	@sh tests/fuzz/run.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(BUILD)/raysift $(FUZZ_TARGETS)
