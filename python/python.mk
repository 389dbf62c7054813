# The Python package armsim (python/): a C extension over libarmsim.so, for Debian's own
# python3 (the one python3-numpy installs into; another python3 may come first on PATH).
#   make python            build/python/armsim: the package and _armsim$(EXT_SUFFIX)
#   make python-install    into $(DESTDIR)$(PY_SITE)/armsim (below)
#   make python-uninstall  removes exactly what python-install put there
#   make bench-python      tests/python/bench.py (make bench runs it)
# docs/python.md says why a C extension and how the package is laid out.
PYTHON_MK_LOADED := 1

PYTHON     ?= /usr/bin/python3
PREFIX     ?= /usr/local
PY_BUILD   := $(BUILD)/python
# where Debian's python3 looks under PREFIX: /usr/lib/python3/dist-packages for its own
# packages (PREFIX=/usr, the .deb), PREFIX/lib/python3.X/dist-packages for a local one
# (/usr/local/lib/python3.11/dist-packages is on its sys.path); PY_SITE= overrides
PY_VERSION := $(shell $(PYTHON) -S -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null)
PY_SITE    ?= $(if $(filter /usr,$(PREFIX)),/usr/lib/python3/dist-packages,$(PREFIX)/lib/python$(PY_VERSION)/dist-packages)
PY_DEST    := $(DESTDIR)$(PY_SITE)/armsim

# the extension's suffix (.cpython-311-x86_64-linux-gnu.so), asked once of that python
# (-S: no site, a few ms); empty when it is missing, and `make python` then says so
PY_EXT_SUFFIX := $(shell $(PYTHON) -S -c 'import sysconfig; print(sysconfig.get_config_var("EXT_SUFFIX"))' 2>/dev/null)
PY_SOURCES := $(wildcard python/armsim/*.py)
PY_COPIES  := $(PY_SOURCES:python/%=$(PY_BUILD)/%)
PY_EXT     := $(PY_BUILD)/armsim/_armsim$(PY_EXT_SUFFIX)
PY_OBJ     := $(PY_BUILD)/_armsim.o

# the library beside the package in the build tree (build/python/armsim -> build) and
# installed (PREFIX/lib/python3[.X]/dist-packages/armsim -> PREFIX/lib)
PY_RPATH   ?= $$ORIGIN/../..:$$ORIGIN/../../..

.PHONY: python python-install python-uninstall bench-python python-check

python: python-check $(PY_EXT) $(PY_COPIES)

python-check:
	@test -n "$(PY_EXT_SUFFIX)" || { echo "python: $(PYTHON) is missing (Debian's python3: apt-get install python3-dev python3-numpy)" >&2; exit 1; }
	@$(PYTHON) -c 'import numpy' 2>/dev/null || { echo "python: $(PYTHON) has no numpy (apt-get install python3-numpy)" >&2; exit 1; }
	@$(PYTHON) -c 'import os, sysconfig; assert os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h"))' 2>/dev/null || { echo "python: no Python.h for $(PYTHON) (apt-get install python3-dev)" >&2; exit 1; }

$(PY_BUILD)/armsim/%.py: python/armsim/%.py
	@mkdir -p $(@D)
	cp $< $@

# Python's and NumPy's headers as system headers: their own warnings are not ours
$(PY_OBJ): python/src/_armsim.c $(wildcard include/armsim/*.h) python/python.mk
	@mkdir -p $(@D)
	$(CC) $(CSTD) $(OPT) $(SAN) $(WARN) $(WERROR) -fPIC -Iinclude \
	  $$($(PYTHON) -c 'import sysconfig, numpy; print("-isystem", sysconfig.get_paths()["include"], "-isystem", numpy.get_include())') \
	  -c $< -o $@

$(PY_EXT): $(PY_OBJ) $(SHLIB)
	@mkdir -p $(@D)
	$(CC) $(OPT) $(SAN) -shared -o $@ $(PY_OBJ) -L$(BUILD) -l:$(SONAME) -Wl,-rpath,'$(PY_RPATH)' -lpthread -lm

python-install: python
	install -d $(PY_DEST)
	install -m 644 $(PY_COPIES) $(PY_DEST)/
	install -m 644 $(PY_EXT) $(PY_DEST)/

# exactly what python-install put there (and the bytecode Python caches beside it), then
# the directory when nothing else is in it
python-uninstall:
	rm -f $(addprefix $(PY_DEST)/,$(notdir $(PY_COPIES)) $(notdir $(PY_EXT)))
	rm -f $(foreach f,$(basename $(notdir $(PY_COPIES))),$(PY_DEST)/__pycache__/$(f).*.pyc)
	-rmdir $(PY_DEST)/__pycache__ 2>/dev/null
	-rmdir $(PY_DEST) 2>/dev/null

bench-python: python
	$(PYTHON) tests/python/bench.py $(BUILD)

# make test runs the Python suite (tests/run.sh): build the package first. A sanitizer
# build (make asan) cannot load its libarmsim.so into a python without the sanitizer's
# runtime first: there the suite says it is skipped, and why.
ifeq ($(SAN),)
test: python
else
test: $(PY_BUILD)/SKIPPED
$(PY_BUILD)/SKIPPED:
	@mkdir -p $(@D)
	echo "a sanitizer build ($(SAN)): the extension cannot load its instrumented libarmsim.so" > $@
endif
