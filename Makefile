# The two commands a user needs: `make pipeline` and `make test`. Everything else follows.
BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RUN_DIR ?= runs/pipeline
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 20

.PHONY: deps configure build pipeline test bench fuzz clean format

deps:
	./scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

pipeline: build
	./$(BUILD_DIR)/gaitcoach pipeline --out $(RUN_DIR)
	./$(BUILD_DIR)/gaitcoach report --run $(RUN_DIR) --out $(RUN_DIR)/report

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

bench: build
	./scripts/run-benchmarks $(BUILD_DIR)

# The LoLA decoder under libFuzzer and AddressSanitizer, in its own clang build directory; the
# corpus it grows stays in $(FUZZ_DIR)/corpus for the next run.
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAITCOACH_FUZZ=ON
	cmake --build $(FUZZ_DIR) --target lola_decoder_fuzz -j $(JOBS)
	mkdir -p $(FUZZ_DIR)/corpus/lola_decoder
	./$(FUZZ_DIR)/fuzz/lola_decoder_fuzz -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	  $(FUZZ_DIR)/corpus/lola_decoder

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
