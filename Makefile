# The suite's entry points (docs/development.md). Each target does the set-up it needs.
SHELL := /bin/bash
.PHONY: build demo test bench lint docs clean

build:
	scripts/setup.sh

demo: build
	scripts/demo.sh

test: build
	scripts/test.sh

bench: build
	scripts/bench.sh

lint: build
	scripts/with_env.sh python -m pytest -q test/test_style.py

docs: build
	scripts/with_env.sh python tools/doc_tables.py --write

clean:
	rm -rf build install log out
