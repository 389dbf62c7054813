# The examples, built against an installed armsim (`make install` at the top, PREFIX
# /usr/local by default); for another PREFIX or a DESTDIR, point pkg-config there:
#   PKG_CONFIG_PATH=$DESTDIR$PREFIX/lib/pkgconfig make PKG_CONFIG='pkg-config --define-prefix'
# and run with LD_LIBRARY_PATH=$DESTDIR$PREFIX/lib. The one-line build:
#   cc -std=c11 -o step_response step_response.c $(pkg-config --cflags --libs armsim)
PKG_CONFIG ?= pkg-config
CFLAGS     ?= -O2 -Wall -Wextra

step_response: step_response.c
	$(CC) -std=c11 $(CFLAGS) -o $@ $< $$($(PKG_CONFIG) --cflags --libs armsim)

clean:
	rm -f step_response

.PHONY: clean
