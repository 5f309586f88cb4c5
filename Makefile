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

demo: build
	$(UNSCATTER) demo-model --out $(BUILD)/demo-model
	$(UNSCATTER) print $(BUILD)/demo-model/demo.obj --up z --profile j750 --out out/demo --force

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900

package: build
	cd $(BUILD) && cpack -G DEB
	@ls $(BUILD)/package/*.deb

clean:
	rm -rf $(BUILD) out

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h')
