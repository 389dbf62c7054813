# armsim: a lumped-element pneumatic continuum arm (the paper's section and Octarm VI), simulated, rendered, served.
# `make run` and `make test` are all a fresh Debian 12 machine needs (see README.md);
# each installs what its goal needs (tools/deps.sh build, run, test, ci), no more.

# --- settings ---------------------------------------------------------------
BUILD    ?= build
CC       ?= cc
OPT      ?= -O2 -g
SAN      ?=
CSTD     := -std=c11 -D_DEFAULT_SOURCE
WARN     := -Wall -Wextra -Wshadow -Wpointer-arith -Wstrict-prototypes -Wmissing-prototypes \
            -Wno-missing-field-initializers
WERROR   := $(if $(CI),-Werror)
PORT     ?= 8080
PREFIX   ?= /usr/local
DESTDIR  ?=
# make deps: what `make run` needs (tools/deps.sh's goals: build, run, mpi, test, ci)
DEPS_GOAL ?= run

# libraries with a pkg-config file, and SUNDIALS, which has none on Debian 12. GSL keeps
# its own CBLAS: its systems (calibrate, modes) are a few unknowns, and a threaded BLAS
# would start a pool in every command (model/linalg.h says why the model has none).
MODEL_PKGS    := libcjson gsl
RENDER_PKGS   := osmesa libpng freetype2 plplot
SERVER_PKGS   := libmicrohttpd
PKGS          := $(MODEL_PKGS) $(RENDER_PKGS) $(SERVER_PKGS)
TEST_PKGS     := libcurl   # the API tests, the benchmarks and the load test only
# read when a test binary is linked, after deps-test has installed it (`make` alone
# never needs it, so the configuration does not ask)
TEST_LIBS      = $(shell pkg-config --libs $(TEST_PKGS))
# SUNDIALS: CVODE and KINSOL built at -O2 from Debian's source package into
# build/sundials (tools/sundials.sh says why); Debian's unoptimized binary libraries
# when that cannot be fetched. One copy serves every build tree (asan, fuzz).
SUNDIALS_DIR  := build/sundials
SUNDIALS_NAMES := sundials_cvode sundials_kinsol sundials_nvecserial \
                  sundials_sunmatrixdense sundials_sunlinsoldense

# --- sources ----------------------------------------------------------------
LIB_SRC  := $(wildcard model/*.c)
LIB_ASM  := model/presets.S
RENDER_SRC := $(wildcard render/*.c)
SERVER_SRC := $(wildcard server/*.c)
CLI_SRC  := $(wildcard cli/*.c)
TEST_SRC := $(filter-out tests/bench.c tests/load.c tests/layering.c tests/trivial.c,$(wildcard tests/*.c))
BENCH_SRC := tests/bench.c

LIB_OBJ   := $(LIB_SRC:%.c=$(BUILD)/%.o) $(LIB_ASM:%.S=$(BUILD)/%.o)
RENDER_OBJ := $(RENDER_SRC:%.c=$(BUILD)/%.o)
SERVER_OBJ := $(SERVER_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ   := $(CLI_SRC:%.c=$(BUILD)/%.o)
TEST_OBJ  := $(TEST_SRC:%.c=$(BUILD)/%.o)
BENCH_OBJ := $(BENCH_SRC:%.c=$(BUILD)/%.o)
DEPS      := $(LIB_OBJ:.o=.d) $(RENDER_OBJ:.o=.d) $(SERVER_OBJ:.o=.d) $(CLI_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(BENCH_OBJ:.o=.d)

# pkg-config flags are read once, after `make deps` has installed the packages
DEPS_GOALS := build run mpi test ci
CONFIG := $(BUILD)/config.mk
NO_CONFIG_GOALS := clean deps $(DEPS_GOALS:%=deps-%) help uninstall python-uninstall
ifneq ($(filter-out $(NO_CONFIG_GOALS),$(or $(MAKECMDGOALS),all)),)
-include $(CONFIG)
endif

ALL_CFLAGS = $(CSTD) $(OPT) $(SAN) $(WARN) $(WERROR) -fPIC -I. -Iinclude $(SUNDIALS_CFLAGS) $(PKG_CFLAGS) -MMD -MP
ALL_LIBS   = $(PKG_LIBS) $(SUNDIALS_LIBS) -lm -lpthread

FUZZ_TARGETS := params_json set schedule measurements pressures http
FUZZ_SECONDS ?= 30
REPLAYS      := $(FUZZ_TARGETS:%=$(BUILD)/fuzz_replay_%)

LOAD_SECONDS ?= 60

# the tests search the bending dampers' default every time: a cache on disk
# (damping.h) would hide a change to the search from them
test test-alone mutate asan valgrind fuzz fuzz-run load golden: export ARMSIM_CACHE := off

.PHONY: all lib deps $(DEPS_GOALS:%=deps-%) test test-bins test-alone run bench load asan valgrind golden \
        fuzz fuzz-run mutate ci install uninstall deb clean help mpi
all: deps-build $(BUILD)/armsim

help:
	@echo "make          build $(BUILD)/armsim and the library (installs the missing Debian packages building needs)"
	@echo "make run      start the server on http://127.0.0.1:$(PORT)/"
	@echo "make test     build and run every test"
	@echo "make ci       what CI runs (.ci/run): make test, test-alone, mutate, asan, valgrind, fuzz, load"
	@echo "make lib      $(SHLIB) (the C API, include/armsim/)"
	@echo "make mpi      $(BUILD)/armsim-mpi: batch, sweep, calibrate, uncertainty over MPI ranks (installs Open MPI)"
	@echo "make install  into DESTDIR+PREFIX (default $(PREFIX)): binary, plugins, library, headers, armsim.pc, data, man page"
	@echo "make uninstall  remove exactly what make install put there (same PREFIX, DESTDIR)"
	@echo "make deb      $(DEB)"
	@echo "make bench    benchmarks (real-time factors)"
	@echo "make asan     the tests under AddressSanitizer + UndefinedBehaviorSanitizer"
	@echo "make golden   rewrite the renderer's golden images (tests/golden/); checks nothing"
	@echo "make test-alone  each C test in a process of its own"
	@echo "make mutate   apply each fault of tests/mutations.txt and show which the tests miss"
	@echo "make fuzz     each libFuzzer target for FUZZ_SECONDS (default 30) s"
	@echo "make valgrind memcheck over simulate, equilibrium, validate, render"
	@echo "make load     the server under load for LOAD_SECONDS (default 60) s"
	@echo "make deps     install what make run needs (DEPS_GOAL=build|run|test|ci; tools/deps.sh holds the list)"
	@echo "make clean    remove $(BUILD)/"

# what each goal needs (tools/deps.sh): make builds, make run serves the page, make test
# tests, make ci runs CI's extra tools
deps:
	@bash tools/deps.sh $(DEPS_GOAL)

$(DEPS_GOALS:%=deps-%):
	@bash tools/deps.sh $(@:deps-%=%)

$(CONFIG): tools/deps.sh tools/sundials.sh Makefile
	@bash tools/deps.sh build
	@mkdir -p $(@D)
	@if bash tools/sundials.sh $(SUNDIALS_DIR); then \
	  echo "SUNDIALS_CFLAGS := -I$(SUNDIALS_DIR)/include -DARM_SUNDIALS_OPTIMIZED=1" > $@.tmp; \
	  echo "SUNDIALS_LIBS := $(SUNDIALS_NAMES:%=$(SUNDIALS_DIR)/lib/lib%.a)" >> $@.tmp; \
	else \
	  echo "warning: linking Debian's unoptimized SUNDIALS; the model runs ~1.7x slower" >&2; \
	  echo "SUNDIALS_CFLAGS := -DARM_SUNDIALS_OPTIMIZED=0" > $@.tmp; \
	  echo "SUNDIALS_LIBS := $(SUNDIALS_NAMES:%=-l%)" >> $@.tmp; \
	fi
	@echo "PKG_CFLAGS := $$(pkg-config --cflags $(PKGS))" >> $@.tmp
	@echo "PKG_LIBS := $$(pkg-config --libs $(PKGS))" >> $@.tmp
	@echo "MODEL_LIBS := $$(pkg-config --libs $(MODEL_PKGS))" >> $@.tmp
	@echo "RENDER_LIBS := $$(pkg-config --libs $(RENDER_PKGS))" >> $@.tmp
	@echo "SERVER_LIBS := $$(pkg-config --libs $(SERVER_PKGS))" >> $@.tmp
	@blas=$$(ls /usr/lib/*/openblas-serial/libopenblas.so.0 2>/dev/null | head -n 1); \
	  if [ -n "$$blas" ]; then echo "PKG_CFLAGS += -DARM_OPENBLAS_SERIAL='\"$$blas\"'" >> $@.tmp; \
	  else echo "warning: no serial OpenBLAS; large systems (N > 14) on SUNDIALS' kernels" >&2; fi
	@mv $@.tmp $@

$(BUILD)/%.o: %.c $(CONFIG)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

# the chain's recursions and the modules' maps (joint.h, inline) have small fixed loops (6x6, 3x6) that
# want unrolling: -O3 there runs Octarm VI 1.3x faster than -O2 (make bench); same
# results, since neither reassociates floating point. Only over the default -O2: asan
# and the others keep their own level.
$(BUILD)/model/chain.o: ALL_CFLAGS += $(patsubst -O2,-O3,$(filter -O2,$(OPT)))

# the preset documents are linked in; rebuild when they change
$(BUILD)/model/presets.o: model/presets.S data/params/paper.json data/params/consistent.json \
                          data/params/table1.json data/paper_tables.csv
	@mkdir -p $(@D)
	$(CC) -c $< -o $@

# the model (no rendering, no HTTP) and the renderer (no HTTP), each a library
# (made anew each time, so that an object whose source is gone leaves with it)
$(BUILD)/libarmsim.a: $(LIB_OBJ)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/librender.a: $(RENDER_OBJ)
	rm -f $@ && $(AR) rcs $@ $^

$(BUILD)/libserver.a: $(SERVER_OBJ)
	rm -f $@ && $(AR) rcs $@ $^

LIBS_ALL := $(BUILD)/libserver.a $(BUILD)/librender.a $(BUILD)/libarmsim.a

# the C library (include/armsim/): the model and the renderer in one shared object,
# libarmsim.so.MAJOR, exporting the headers' functions alone (tools/libarmsim.map)
VERSION       := $(shell sed -n 's/^\#define ARMSIM_VERSION_STRING "\(.*\)"/\1/p' include/armsim/common.h)
VERSION_MAJOR := $(firstword $(subst ., ,$(VERSION)))
SONAME        := libarmsim.so.$(VERSION_MAJOR)
SHLIB         := $(BUILD)/libarmsim.so.$(VERSION)

SHLIB_LINKS   := $(SHLIB) $(BUILD)/$(SONAME) $(BUILD)/libarmsim.so

$(SHLIB): $(LIB_OBJ) $(RENDER_OBJ) tools/libarmsim.map
	$(CC) $(OPT) $(SAN) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=tools/libarmsim.map -Wl,--no-undefined \
	  -o $@ $(LIB_OBJ) $(RENDER_OBJ) $(RENDER_LIBS) $(MODEL_LIBS) $(SUNDIALS_LIBS) -ldl -lm -lpthread

# the run-time name (the soname) and the link-time name, made again if removed
$(BUILD)/$(SONAME): $(SHLIB)
	ln -sfn $(notdir $<) $@
$(BUILD)/libarmsim.so: $(BUILD)/$(SONAME)
	ln -sfn $(notdir $<) $@

lib: deps-build $(SHLIB_LINKS)
all: $(SHLIB_LINKS)

# armsim itself holds the CLI and the model; the renderer (OSMesa, PLplot) and the server
# (libmicrohttpd) are plugins it loads on first use (cli/plugin.c), so that a command
# that neither renders nor serves starts in milliseconds: libOSMesa alone costs ~65 ms
# to load. The plugins call the model and the CLI's helpers in the executable (-rdynamic,
# the whole model archive kept).
CLI_CORE_OBJ := $(filter-out $(BUILD)/cli/cmd_render.o $(BUILD)/cli/cmd_serve.o,$(CLI_OBJ))
PLUGINS := $(BUILD)/armsim-render.so $(BUILD)/armsim-serve.so

$(BUILD)/armsim: $(CLI_CORE_OBJ) $(BUILD)/libarmsim.a | $(PLUGINS)
	$(CC) $(OPT) $(SAN) -rdynamic -o $@ $(CLI_CORE_OBJ) -Wl,--whole-archive $(BUILD)/libarmsim.a \
	  -Wl,--no-whole-archive $(MODEL_LIBS) $(SUNDIALS_LIBS) -ldl -lm -lpthread

$(BUILD)/armsim-render.so: $(BUILD)/cli/cmd_render.o $(RENDER_OBJ)
	$(CC) $(OPT) $(SAN) -shared -o $@ $^ $(RENDER_LIBS) -lm

$(BUILD)/armsim-serve.so: $(BUILD)/cli/cmd_serve.o $(SERVER_OBJ) $(BUILD)/armsim-render.so
	$(CC) $(OPT) $(SAN) -shared -o $@ $(BUILD)/cli/cmd_serve.o $(SERVER_OBJ) \
	  -L$(BUILD) -l:armsim-render.so -Wl,-rpath,'$$ORIGIN' $(SERVER_LIBS) -lm -lpthread

# --- many machines: build/armsim-mpi ---------------------------------------------
# the same CLI with the farm (cli/farm.h) over MPI ranks: mpi/farm_mpi.c instead of
# cli/farm_local.c. build/armsim never links MPI (its start-up stays in milliseconds) and
# `make` alone needs no Open MPI: mpicc's flags are read only when these rules run,
# after deps-mpi has installed it. The plugins are found beside the binary, as armsim's.
MPI_CFLAGS = $(shell mpicc --showme:compile)
MPI_LIBS   = $(shell mpicc --showme:link)
MPI_CLI_OBJ := $(filter-out $(BUILD)/cli/farm_local.o,$(CLI_CORE_OBJ)) $(BUILD)/mpi/farm_mpi.o

mpi: deps-mpi $(BUILD)/armsim-mpi

$(BUILD)/mpi/farm_mpi.o: mpi/farm_mpi.c $(CONFIG) | deps-mpi
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) $(MPI_CFLAGS) -c $< -o $@

$(BUILD)/armsim-mpi: $(MPI_CLI_OBJ) $(BUILD)/libarmsim.a | $(PLUGINS) deps-mpi
	$(CC) $(OPT) $(SAN) -rdynamic -o $@ $(MPI_CLI_OBJ) -Wl,--whole-archive $(BUILD)/libarmsim.a \
	  -Wl,--no-whole-archive $(MODEL_LIBS) $(SUNDIALS_LIBS) $(MPI_LIBS) -ldl -lm -lpthread

# the MPI farm alone, with faults on demand (tests/mpi.sh)
$(BUILD)/farm-mpi-test: $(BUILD)/mpi/farm_test.o $(BUILD)/mpi/farm_mpi.o $(BUILD)/cli/farm.o | deps-mpi
	$(CC) $(OPT) $(SAN) -o $@ $^ $(MPI_LIBS) -lpthread

-include $(BUILD)/mpi/farm_mpi.d $(BUILD)/mpi/farm_test.d

$(BUILD)/test_armsim: $(TEST_OBJ) $(LIBS_ALL)
	$(CC) $(OPT) $(SAN) -o $@ $^ $(ALL_LIBS) $(TEST_LIBS)

$(BUILD)/bench: $(BENCH_OBJ) $(BUILD)/tests/serve_util.o $(LIBS_ALL)
	$(CC) $(OPT) $(SAN) -o $@ $^ $(ALL_LIBS) $(TEST_LIBS)

# the C suite (model, CLI, renderer, HTTP API against a live server), the fuzz corpora
# replayed, then the page in headless Chromium (Playwright); one closing line sums them
# (tests/run.sh)
test: deps-test test-bins
	@bash tests/run.sh $(BUILD)

# what the tests run, built (make mutate rebuilds these after each fault); the install
# test's make install builds the man page
test-bins: $(BUILD)/armsim $(BUILD)/test_armsim $(REPLAYS) $(BUILD)/test_layering $(SHLIB_LINKS) \
           $(BUILD)/armsim-mpi $(BUILD)/farm-mpi-test

# the tests' own objects include curl's headers: after deps-test has installed them
$(TEST_OBJ) $(BENCH_OBJ) $(BUILD)/tests/serve_util.o: | deps-test

# the parameter, kinematics and dynamics objects alone, with libm, cJSON and CVODE's
# library (its dense kernels): a call from them to a higher layer fails this link
LAYER_BASE := util params params_io chain objects model linalg
$(BUILD)/test_layering: tests/layering.c $(LAYER_BASE:%=$(BUILD)/model/%.o) $(BUILD)/model/presets.o
	$(CC) $(ALL_CFLAGS) -o $@ $^ -lcjson $(word 1,$(SUNDIALS_LIBS)) -lm

# every C test alone, in a process of its own: none may depend on another having run
test-alone: deps-test test-bins
	@bash tests/alone.sh $(BUILD)

# each deliberate fault of tests/mutations.txt in a scratch copy of the tree
# (build/mutate), with the tests it names; fails when one survives (tools/mutate.py)
mutate: deps-test test-bins
	python3 tools/mutate.py

# every fuzz target's corpus replayed without libFuzzer (seeds and what runs found)
$(BUILD)/fuzz_replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c tests/fuzz/fuzz.h $(LIBS_ALL)
	$(CC) $(ALL_CFLAGS) -Itests/fuzz -o $@ tests/fuzz/fuzz_$*.c tests/fuzz/replay.c $(LIBS_ALL) $(ALL_LIBS)

# libFuzzer with ASan + UBSan, in a build tree of its own; new inputs land in
# build/fuzz/corpus/TARGET, crashes in build/fuzz/crash-TARGET-*
fuzz: deps-ci
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp $(MAKE) BUILD=build/fuzz CC=clang OPT="-O1 -g" \
	  SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all" fuzz-run

fuzz-run: $(FUZZ_TARGETS:%=$(BUILD)/fuzz_%)
	@rm -f $(BUILD)/fuzz-summary.txt
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(BUILD)/corpus/$$t; \
	  $(BUILD)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=$(BUILD)/crash-$$t- \
	    $(BUILD)/corpus/$$t tests/fuzz/$$t > $(BUILD)/fuzz-$$t.log 2>&1 || \
	    { tail -40 $(BUILD)/fuzz-$$t.log; echo "fuzz: $$t failed"; exit 1; }; \
	  echo "$$t: $$(grep -o 'number_of_executed_units: [0-9]*' $(BUILD)/fuzz-$$t.log | cut -d' ' -f2) runs in $(FUZZ_SECONDS) s, corpus $$(ls $(BUILD)/corpus/$$t | wc -l)" | tee -a $(BUILD)/fuzz-summary.txt; \
	done

$(BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(LIBS_ALL)
	$(CC) $(ALL_CFLAGS) -fsanitize=fuzzer -Itests/fuzz -o $@ tests/fuzz/fuzz_$*.c $(LIBS_ALL) $(ALL_LIBS)

# the live visualiser on http://127.0.0.1:$(PORT)/
run: deps-run $(BUILD)/armsim
	$(BUILD)/armsim serve --port $(PORT)

bench: deps-test $(BUILD)/bench $(BUILD)/armsim $(BUILD)/trivial $(BUILD)/armsim-mpi
	$(BUILD)/bench --armsim $(BUILD)/armsim
	bash tests/bench_mpi.sh $(BUILD)
	$(MAKE) --no-print-directory bench-python

# what start-up is measured against: a C program that does nothing
$(BUILD)/trivial: tests/trivial.c
	$(CC) -O2 -o $@ $<

# the server under load: 100 streams, 50 clients, LOAD_SECONDS s (tests/load.c)
$(BUILD)/load: tests/load.c $(BUILD)/tests/serve_util.o $(CONFIG)
	$(CC) $(ALL_CFLAGS) -o $@ tests/load.c $(BUILD)/tests/serve_util.o $(TEST_LIBS)

load: deps-test $(BUILD)/armsim $(BUILD)/load
	$(BUILD)/load $(BUILD)/armsim $(LOAD_SECONDS)

# memcheck over the CLI commands (tests/valgrind.sh)
valgrind: deps-ci $(BUILD)/armsim
	bash tests/valgrind.sh $(BUILD)/armsim

# rewrite tests/golden/*.png from the current renderer (after an intended change)
golden: deps-test $(BUILD)/test_armsim
	$(BUILD)/test_armsim --write-golden

# the whole C test suite again, instrumented, in a build tree of its own
asan: deps-test
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp $(MAKE) BUILD=build/asan OPT="-O1 -g" \
	  SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" test

# what CI runs (.ci/run is `make ci`), on a fresh Debian 12 machine: every test, each C
# test alone, the mutations (every listed fault caught), the tests under ASan + UBSan,
# valgrind over the CLI, each fuzz target for 30 s, the server under load for 60 s;
# warnings are errors
ci: export CI := true
ci: deps-ci
	$(MAKE) test
	$(MAKE) test-alone
	$(MAKE) mutate
	$(MAKE) asan
	$(MAKE) valgrind
	$(MAKE) fuzz FUZZ_SECONDS=30
	$(MAKE) load LOAD_SECONDS=60

# --- installing -------------------------------------------------------------
# make install PREFIX=/usr/local DESTDIR=...: bin/armsim, its plugins in lib/armsim/, the
# library, the headers, lib/pkgconfig/armsim.pc, the data and the page in share/armsim/,
# the man page, and the Python package (python/python.mk's python-install, when there
# is one: PYTHON_MK_LOADED); make uninstall removes exactly that (tools/install.sh keeps
# a manifest, the directories python-install made noted in it too)
ifneq ($(filter install uninstall,$(MAKECMDGOALS)),)
  ifeq ($(strip $(PREFIX)),)
    $(error PREFIX is empty; give an absolute path, e.g. PREFIX=/usr/local)
  endif
  ifneq ($(words $(PREFIX)),1)
    $(error PREFIX '$(PREFIX)' holds spaces; give one absolute path)
  endif
  ifeq ($(filter /%,$(PREFIX)),)
    $(error PREFIX '$(PREFIX)' is relative; give an absolute path, e.g. PREFIX=/usr/local)
  endif
endif
INSTALL_SH = bash tools/install.sh $(1) $(BUILD) '$(PREFIX)' '$(DESTDIR)' $(VERSION)

# deps-run: the page's npm packages (web/node_modules) are installed with it
install: deps-run $(BUILD)/armsim $(PLUGINS) $(SHLIB_LINKS) $(BUILD)/armsim.1
	@$(call INSTALL_SH,install)
	$(if $(PYTHON_MK_LOADED),@$(call INSTALL_SH,dirs-before))
	$(if $(PYTHON_MK_LOADED),@$(MAKE) --no-print-directory python-install PREFIX='$(PREFIX)' DESTDIR='$(DESTDIR)')
	$(if $(PYTHON_MK_LOADED),@$(call INSTALL_SH,adopt-dirs))

uninstall:
	$(if $(PYTHON_MK_LOADED),@$(MAKE) --no-print-directory python-uninstall PREFIX='$(PREFIX)' DESTDIR='$(DESTDIR)')
	@$(call INSTALL_SH,uninstall)

# the man page, from --help and --version (help2man), each command's --help added
$(BUILD)/armsim.1: $(BUILD)/armsim $(PLUGINS) tools/man.sh
	bash tools/man.sh $(BUILD)/armsim $@

# the Debian package: an install with PREFIX=/usr, Depends from tools/deps.sh's table
# (the run-time packages of what the build installed; SUNDIALS' none when it is linked
# in, Python's none without python/)
DEB_ARCH := $(shell dpkg --print-architecture 2>/dev/null || echo amd64)
DEB      := $(BUILD)/armsim_$(VERSION)_$(DEB_ARCH).deb
DEB_SKIP  = $(if $(filter -DARM_SUNDIALS_OPTIMIZED=1,$(SUNDIALS_CFLAGS)),libsundials-dev) \
            $(if $(PYTHON_MK_LOADED),,python3-dev python3-numpy)

deb: deps-run $(BUILD)/armsim $(PLUGINS) $(SHLIB_LINKS) $(BUILD)/armsim.1
	rm -rf $(BUILD)/deb
	@$(MAKE) --no-print-directory install PREFIX=/usr DESTDIR=$(CURDIR)/$(BUILD)/deb
	bash tools/deb.sh $(BUILD)/deb $(DEB) $(VERSION) $(DEB_ARCH) "$$(bash tools/deps.sh --runtime $(DEB_SKIP))"

clean:
	rm -rf $(BUILD)

# the Python package (python/python.mk: make python)
-include python/python.mk

-include $(DEPS)
