# autowpt — the two commands of the README, and a few more for developers (`make help`).

BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
AUTOWPT    := $(BUILD)/src/cli/autowpt

PREFIX     ?= /usr/local

.PHONY: all help deps build build-cli build-asan python test demo bench fuzz install clean

all: build

help:
	@echo "make demo      install dependencies if missing, build the CLI, plan examples/paper-500.json"
	@echo "               with ATOM and the shipped model (models/atom-paper/model.pt), verify the plan"
	@echo "make test      install dependencies if missing, build, run the whole suite through ctest"
	@echo "               (release build, then the torch-free tests again under ASan + UBSan)"
	@echo "make build     the release build of everything in build/ (CLI, plugin, tests, benchmarks, Python)"
	@echo "make build-cli only what the demo runs: the CLI, the neural plugin and the shipped model"
	@echo "make python    the Python package into build/python (PYTHONPATH=build/python)"
	@echo "make bench     build/bench/bench_quality: the classical planners against bench/data"
	@echo "make fuzz SECONDS=N   the libFuzzer harnesses with clang, each for N seconds"
	@echo "make install [PREFIX=/usr/local]   the CLI, plugin, shipped model and Python package"
	@echo "make clean     remove build/ and build-asan/"

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) -j$(JOBS)

# Only what the demo runs: the CLI, the neural plugin and the shipped model (no tests, no
# benchmarks), so a user's first command does not wait for the whole suite to compile.
build-cli: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) -j$(JOBS) --target autowpt

# The Python package in the build tree (build/python/autowpt): with PYTHONPATH=$(BUILD)/python,
# `import autowpt` works (README, "From Python").
python: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > /dev/null
	@cmake --build $(BUILD) -j$(JOBS) --target autowpt_python

# The torch-free core, CLI and tests with AddressSanitizer and UBSan.
build-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DAUTOWPT_SANITIZE=ON \
	  -DAUTOWPT_WITH_TORCH=OFF -DAUTOWPT_BUILD_BENCH=OFF > /dev/null
	@cmake --build $(ASAN_BUILD) -j$(JOBS)

test: build build-asan
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)
	ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) -L "core|cli"

demo: build-cli
	$(AUTOWPT) plan examples/paper-500.json --solver atom --model models/atom-paper/model.pt -o plan.json --map map.svg
	$(AUTOWPT) verify examples/paper-500.json plan.json
	@echo "wrote plan.json and map.svg"

# PREFIX/bin/autowpt, PREFIX/lib/autowpt/libautowpt_neural_plugin.so, PREFIX/share/autowpt/models/.
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

SECONDS ?= 60
fuzz:
	scripts/fuzz.sh $(SECONDS)

bench: build
	$(BUILD)/bench/bench_quality

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
