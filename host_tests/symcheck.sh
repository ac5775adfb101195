#!/bin/sh
# symcheck.sh NM OBJ... - fail when a library object references heap, stdio or process-exit
# functions. Firmware code must not. Prints each offending object and symbol; exit 1 if any.
nm_tool=$1; shift
[ $# -gt 0 ] || { echo "symcheck: no objects given" >&2; exit 2; }
bad='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|_malloc_r|_free_r|_calloc_r|_realloc_r|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|puts|fputs|putchar|fputc|putc|fwrite|fopen|fclose|fflush|perror|scanf|sscanf|fscanf|getchar|exit|_exit|_Exit|abort|atexit|quick_exit|__assert_fail|__assert_func|stdout|stderr|stdin|_impure_ptr|sbrk|_sbrk)$'
status=0
for obj in "$@"; do
  syms=$("$nm_tool" -u "$obj" 2>/dev/null) || { echo "symcheck: cannot read $obj" >&2; exit 2; }
  found=$(printf '%s\n' "$syms" | awk '{print $NF}' | sed 's/@.*//' | grep -E "$bad")
  if [ -n "$found" ]; then
    echo "symcheck: $obj references forbidden symbols: $(echo $found)"
    status=1
  fi
done
[ $status -eq 0 ] && echo "symcheck: $# objects clean (no heap, stdio or exit)"
exit $status
