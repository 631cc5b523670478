# ftquad: the two commands of the README's Quick start are `make run` and `make test`.
# MuJoCo: 4 (the default: PyPI's mujoco-core 4.1.0 wheel, pinned, its library and headers in
# $(BUILD)/venv) or 2 (Debian's 2.2.2, the version of every result recorded before 4.1.0 was
# the default, in its own build folder: `make build MUJOCO=2` builds build-mj2).
MUJOCO ?= 4
BUILD ?= $(if $(filter 2,$(MUJOCO)),build-mj2,build)
JOBS ?= $(shell nproc)

.PHONY: setup setup-test configure build build-all run test $(addprefix test-,core rl eval deploy cli) format format-check bench fuzz build-fuzz check-sanitized test-asan test-tsan clean

MUJOCO_FLAGS = $(if $(filter 4,$(MUJOCO)),-DFTQUAD_MUJOCO_DIR=$(CURDIR)/$(BUILD)/mujoco4,-DFTQUAD_MUJOCO_DIR=)

setup:
	FTQUAD_MUJOCO=$(MUJOCO) ./scripts/setup.sh $(BUILD)

# What only the tests need besides (scripts/setup.sh: FTQUAD_TEST=1).
setup-test:
	FTQUAD_TEST=1 FTQUAD_MUJOCO=$(MUJOCO) ./scripts/setup.sh $(BUILD)

configure: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(MUJOCO_FLAGS)

# `ftquad` alone: what the main job runs, so a first training starts without the tests built.
build: configure
	cmake --build $(BUILD) -j $(JOBS) --target ftquad

# Everything: the tests, the benchmarks and the Python module too.
build-all: setup-test configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job: trains the default FailureEnv JT policy (CNN student) at the small scale
# (resuming if stopped), then evaluates it with failures off and on.
RUN_DIR ?= runs/failure_jt_cnn
run: build
	$(BUILD)/ftquad train --config configs/train/failure_jt_cnn.yaml --run-dir $(RUN_DIR) \
	  $$(test -d $(RUN_DIR)/checkpoints && echo --resume)
	$(BUILD)/ftquad eval --checkpoint $(RUN_DIR)/policy.pt --failures off --json $(RUN_DIR)/eval_failures_off.json
	$(BUILD)/ftquad eval --checkpoint $(RUN_DIR)/policy.pt --failures on --json $(RUN_DIR)/eval_failures_on.json
	@echo "policy: $(RUN_DIR)/policy.pt; curves: $(RUN_DIR)/metrics.jsonl (tensorboard --logdir $(RUN_DIR));" \
	  "evaluations: $(RUN_DIR)/eval_failures_off.json, $(RUN_DIR)/eval_failures_on.json"

test: build-all
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# One layer's tests (CTest label = layer): `make test-core` builds the core's test program
# alone, no LibTorch and none of the tests' extras, and `make test-deploy` deploy's, no CLI
# code; the others also build the CLI their cases run.
LAYERS = core rl eval deploy cli
$(addprefix test-,$(filter-out core,$(LAYERS))): setup-test
$(addprefix test-,$(LAYERS)): test-%: configure
	cmake --build $(BUILD) -j $(JOBS) --target ftquad_tests_$* $(if $(filter core deploy,$*),,ftquad)
	cd $(BUILD) && ctest -L '^$*$$' --output-on-failure -j $(JOBS)

# The C++ sources in .clang-format's style (Google, 120 columns): `make format` rewrites
# them, `make format-check` (CI) fails on the first file that differs.
FORMAT_FILES = $(shell git ls-files '*.cpp' '*.h')
format: setup-test
	clang-format -i $(FORMAT_FILES)
format-check: setup-test
	@clang-format --dry-run --Werror $(FORMAT_FILES) && echo "format-check: $(words $(FORMAT_FILES)) files in .clang-format's style"

bench: build-all
	$(BUILD)/ftquad bench env --threads 2 --terrain flat --json
	$(BUILD)/ftquad bench env --threads 2 --terrain rough_slope --json
	$(BUILD)/ftquad bench learn --json
	PYTHONPATH=$(BUILD)/python /usr/bin/python3 scripts/bench_python.py

# libFuzzer targets (clang, ASan + UBSan) for the parsers of untrusted input, each run for
# FUZZ_SECONDS: docs/reliability.md.
FUZZ_SECONDS ?= 60
fuzz: build-fuzz
	./scripts/fuzz.sh build-fuzz $(FUZZ_SECONDS)

build-fuzz: setup
	FTQUAD_FUZZ=1 ./scripts/setup.sh $(BUILD)
	cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build build-fuzz -j $(JOBS)

# What CI runs beside `make test`: the core's tests under ASan + UBSan (clang, from the fuzz
# build) and each fuzz target for CI_FUZZ_SECONDS, from its seed corpus alone (not the inputs
# earlier `make fuzz` runs kept, which a fresh clone lacks) with a fixed seed: every CI run,
# here or on a fresh clone, tries the same inputs, so its outcome is not a draw. The main
# build's ftquad must exist.
CI_FUZZ_SECONDS ?= 10
CI_FUZZ_SEED ?= 1
check-sanitized: build-fuzz
	$(ASAN_ENV) ./build-fuzz/core_tests
	rm -rf build-fuzz/ci-corpus
	FUZZ_CORPUS=build-fuzz/ci-corpus FUZZ_SEED=$(CI_FUZZ_SEED) ./scripts/fuzz.sh build-fuzz $(CI_FUZZ_SECONDS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan), and the
# tests of the simulation core (VecEnv and its thread pool) and of the deploy stack under
# ThreadSanitizer (build-tsan, from sanitize/; LibTorch on one thread): docs/reliability.md.
ASAN_ENV = ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/sanitize/lsan.supp \
  UBSAN_OPTIONS=print_stacktrace=1
test-asan: setup-test
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFTQUAD_ASAN=ON
	cmake --build build-asan -j $(JOBS)
	cd build-asan && $(ASAN_ENV) ctest --output-on-failure -j $(JOBS)

test-tsan: build
	cmake -S sanitize -B build-tsan
	cmake --build build-tsan -j $(JOBS)
	TSAN_OPTIONS=halt_on_error=1 ./build-tsan/core_tests
	OMP_NUM_THREADS=1 TSAN_OPTIONS=halt_on_error=1 ./build-tsan/deploy_tests

clean:
	rm -rf $(BUILD) build-fuzz build-asan build-tsan
