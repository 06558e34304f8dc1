/* Test harness for the float (firmware) build: evaluates generated functions on inputs read
 * from a text file and prints the outputs. The function table (table.h) is written by the
 * Python test from the manifest. Line format, in and out: "<index> <value> <value> ...". */
#include <stdio.h>
#include <stdlib.h>

#include "table.h"

#define MAX_VALUES 4096

int main(int argc, char** argv) {
  static float in[MAX_VALUES], out[MAX_VALUES], w[MAX_VALUES];
  static int iw[MAX_VALUES];
  const float* arg[64];
  float* res[64];
  FILE* f;
  int index;
  if (argc != 2) {
    fprintf(stderr, "usage: %s INPUTS\n", argv[0]);
    return 2;
  }
  f = fopen(argv[1], "r");
  if (!f) {
    perror(argv[1]);
    return 2;
  }
  while (fscanf(f, "%d", &index) == 1) {
    const struct entry* e = &TABLE[index];
    int k, i, off = 0;
    if (e->sz_arg > 64 || e->sz_res > 64 || e->sz_w > MAX_VALUES || e->sz_iw > MAX_VALUES) {
      fprintf(stderr, "work sizes of %s exceed the harness buffers\n", e->name);
      return 3;
    }
    for (k = 0; k < e->n_in; ++k) {
      arg[k] = in + off;
      for (i = 0; i < e->in_size[k]; ++i) {
        double v;
        if (fscanf(f, "%lf", &v) != 1) { fprintf(stderr, "short input\n"); return 4; }
        in[off++] = (float)v;
      }
    }
    off = 0;
    for (k = 0; k < e->n_out; ++k) {
      res[k] = out + off;
      off += e->out_size[k];
    }
    if (e->fn(arg, res, iw, w, 0) != 0) { fprintf(stderr, "%s failed\n", e->name); return 5; }
    printf("%d", index);
    for (i = 0; i < off; ++i) printf(" %.9e", (double)out[i]);
    printf("\n");
  }
  fclose(f);
  return 0;
}
