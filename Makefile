# The two commands a user needs: `make pipeline` and `make test`. Everything else follows.
BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RUN_DIR ?= runs/pipeline
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 20
SANITIZE_DIR ?= build-sanitize
# ctest's timeout for one test under the sanitizers (ctest's own default is 1500 s too; stated so
# that a slow instrumented end-to-end test is given the time, not taken for a hang).
SANITIZE_TIMEOUT ?= 1500

.PHONY: deps configure build pipeline test test-long odr-check sanitize bench fuzz clean format

deps:
	./scripts/install-deps

# A new build folder is made with Ninja (scripts/install-deps installs it): it keeps both cores
# compiling across targets, where make waits for each library before the next. A folder made
# earlier keeps its generator (CMake refuses to change it).
GENERATOR = $$(test -f $(1)/CMakeCache.txt || echo -G Ninja)

configure: deps
	cmake -S . -B $(BUILD_DIR) $(call GENERATOR,$(BUILD_DIR)) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

pipeline: build
	./$(BUILD_DIR)/gaitcoach pipeline --out $(RUN_DIR)
	./$(BUILD_DIR)/gaitcoach report --run $(RUN_DIR) --out $(RUN_DIR)/report

test: build odr-check
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -LE long

# The tests too long for `make test` (label `long`: the pipeline run twice, with and without
# shards, about 5 minutes on 2 cores); `.ci/run` runs them after it.
test-long: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L long

# The One Definition Rule check (docs/architecture.md): the build's own objects carry GCC's
# intermediate language, and the target odr_check merges that of every library and of the binary
# with -Werror=odr, generating no code; a type or function that two translation units define
# differently fails it, naming both.
odr-check: build
	cmake --build $(BUILD_DIR) -j $(JOBS) --target odr_check

# Everything built with AddressSanitizer (and LeakSanitizer) and UndefinedBehaviorSanitizer in its
# own build directory, then every test. Any report aborts the process, so the test fails. The
# options are exported for the build too: gtest_discover_tests runs the test binaries.
SANITIZER_ENV = \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:abort_on_error=1 \
  LSAN_OPTIONS=report_objects=1:suppressions=$(CURDIR)/tests/sanitizers/lsan.supp

sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) $(call GENERATOR,$(SANITIZE_DIR)) -DCMAKE_BUILD_TYPE=Debug -DGAITCOACH_SANITIZE=ON \
	  -DGAITCOACH_BENCHMARKS=OFF
	$(SANITIZER_ENV) cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && $(SANITIZER_ENV) ctest --output-on-failure -j $(JOBS) -LE long \
	  --timeout $(SANITIZE_TIMEOUT)

bench: build
	./scripts/run-benchmarks $(BUILD_DIR)

# Every reader under libFuzzer, AddressSanitizer and UBSan (tests/fuzz/), in its own clang build
# directory, each target for FUZZ_SECONDS: the committed seeds (tests/fuzz/corpus/<target>) and
# what earlier runs found ($(FUZZ_DIR)/corpus/<target>, kept for the next run). A crash is saved
# as $(FUZZ_DIR)/artifacts/<target>-crash-...; commit it under tests/fuzz/corpus/<target>/ once
# fixed, and `make test` replays it. FUZZ_TARGETS chooses some.
FUZZ_TARGETS ?= lola_decoder_fuzz urdf_fuzz uncertainty_fuzz cycle_dir_fuzz demo_dir_fuzz \
  policy_dir_fuzz scenario_fuzz baseline_fuzz
fuzz:
	./scripts/install-deps build fuzz
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) $(call GENERATOR,$(FUZZ_DIR)) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAITCOACH_FUZZ=ON
	cmake --build $(FUZZ_DIR) --target $(FUZZ_TARGETS) -j $(JOBS)
	set -e; export LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp; \
	for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t $(FUZZ_DIR)/artifacts; \
	  echo "== $$t"; \
	  ./$(FUZZ_DIR)/fuzz/$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=$(FUZZ_DIR)/artifacts/$$t- \
	    $(FUZZ_DIR)/corpus/$$t tests/fuzz/corpus/$$t; \
	done

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR) $(FUZZ_DIR)
