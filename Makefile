# ftquad: the two commands of the README's Quick start are `make run` and `make test`.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: setup build run test bench clean

setup:
	./scripts/setup.sh

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

# The main job (until the learning issue lands): a demonstration rollout of the A1 on
# FailureEnv, with a calf lock at 2 s, written to runs/demo_rollout.json.
run: build
	mkdir -p runs
	$(BUILD)/ftquad rollout --config configs/env/failure.yaml --controller sine --seconds 6 \
	  --lock FR_calf@2.0:0.05 --out runs/demo_rollout.json
	@echo "demo rollout written to runs/demo_rollout.json"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/ftquad bench env --threads 2 --terrain flat --json
	$(BUILD)/ftquad bench env --threads 2 --terrain rough_slope --json

clean:
	rm -rf $(BUILD)
