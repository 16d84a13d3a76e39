# The two commands a user needs: `make pipeline` and `make test`. Everything else follows.
BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RUN_DIR ?= runs/pipeline

.PHONY: deps configure build pipeline test bench fuzz clean format

deps:
	./scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

pipeline: build
	./$(BUILD_DIR)/gaitcoach pipeline --out $(RUN_DIR)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

bench: build
	./scripts/run-benchmarks $(BUILD_DIR)

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
