# Airbag Fold. On a fresh Debian 12 machine, as root:
#   make demo   set up (idempotent), fold the paper's bag four times into out/, compare
#   make test   set up (with test packages) and run the whole test suite
SHELL := /bin/bash
PY := tools/freecad-python

.PHONY: setup setup-test demo test test-core test-io test-app test-gui gui-pictures bench clean

setup:
	tools/setup.sh

setup-test:
	tools/setup.sh --test

demo: setup
	./airbagfold run examples/paper_case_study.json --out out
	./airbagfold paper-table out/report.json

test: setup-test
	$(PY) -m pytest -q tests

test-core:
	$(PY) -m pytest -q tests/core

test-io:
	$(PY) -m pytest -q tests/io

test-app:
	$(PY) -m pytest -q tests/app

test-gui:
	$(PY) -m pytest -q tests/gui

# the README's GUI pictures: run the GUI workflow test, copy its screenshots to docs/images/
gui-pictures:
	$(PY) tools/gui_pictures.py --run

clean:
	rm -rf out tests/artifacts .pytest_cache
