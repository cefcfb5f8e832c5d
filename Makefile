# agv_ws: the two commands a user needs are `make experiment` and `make test`; both set up and
# build first. Every recipe runs with the system Python first on PATH (ROS lives there).
SHELL := /bin/bash
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)
export PYENV_VERSION := system
WS := $(CURDIR)
ENV := source $(WS)/scripts/env.sh
SCENARIO ?= paper_experiment
SEEDS ?= 1
CATKIN := catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON

.PHONY: setup build test lint experiment suite bench firmware clean help

help:
	@echo "make experiment   set up, build, run the paper's experiment in the simulator, write the report"
	@echo "                  (SCENARIO=NAME|PATH: any scenario; its file decides the team)"
	@echo "make suite        every scenario of src/agv_description/config/scenarios/ for SEEDS seeds (default 1),"
	@echo "                  summarised in results/suite-<time>/summary.{json,md} and results/suite/"
	@echo "make test         set up, build, run every test (what CI runs)"
	@echo "make setup | build | lint | bench | firmware | clean"

setup:
	@bash scripts/setup.sh

build: setup
	@$(ENV) && $(CATKIN) > build.log 2>&1 || { tail -n 40 build.log; echo "build failed (build.log)"; exit 1; }
	@rm -f build.log; echo "build: done (devel/setup.bash)"
	@if [ -f src/rotating_platform_arduino/firmware/Makefile ]; then $(MAKE) --no-print-directory firmware; fi

firmware:
	@$(ENV) && $(MAKE) --no-print-directory -C src/rotating_platform_arduino/firmware

lint: setup
	@$(ENV) && ruff check --no-cache $$(scripts/python_files.sh) && \
	  vermin -q --no-tips --eval-annotations --target=3.8- --violations $$(scripts/python_files.sh) && echo "lint: clean"

test: build
	@bash scripts/run_tests.sh

experiment: build
	@if [ -x src/agv_lab/scripts/run_experiment ]; then \
	  $(ENV) && src/agv_lab/scripts/run_experiment --scenario $(SCENARIO); \
	else echo "experiment: not built yet (the bringup issue delivers it)"; exit 1; fi

suite: build
	@$(ENV) && src/agv_lab/scripts/run_suite --seeds $(SEEDS)

bench: build
	@$(ENV) && python3 scripts/bench.py

clean:
	rm -rf build devel install results
