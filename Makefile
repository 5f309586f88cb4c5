# The two commands of the README: `make demo` and `make test`. Both install what is missing
# (Debian 12, apt), configure and build first.
BUILD ?= build
JOBS ?= $(shell nproc)
UNSCATTER = $(BUILD)/bin/unscatter

.PHONY: deps build demo test package clean format

deps:
	bash packaging/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS)

# The demo cube at 8 mm in compensate mode, with its quality report against the direct mode:
# about 2 minutes on 2 cores (BENCHMARKS.md).
demo: build
	$(UNSCATTER) demo-model --out $(BUILD)/demo-model
	$(UNSCATTER) print $(BUILD)/demo-model/demo.obj --up z --size-mm 8 --profile j750 \
	  --mode compensate --report-spp 64 --out out/demo --force
	@echo "report: $$(pwd)/out/demo/report.html"

# The test suite, then every parser's fuzz target for FUZZ_SECONDS each (a separate clang
# build of the parsers only, in $(BUILD)-fuzz; tests/fuzz/run.sh).
FUZZ_SECONDS ?= 20
test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900
	FUZZ_BUILD=$(BUILD)-fuzz JOBS=$(JOBS) bash tests/fuzz/run.sh $(FUZZ_SECONDS)

package: build
	cd $(BUILD) && cpack -G DEB
	@ls $(BUILD)/package/*.deb

clean:
	rm -rf $(BUILD) out

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h')
