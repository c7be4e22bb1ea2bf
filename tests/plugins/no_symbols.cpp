// A shared library without auvlab's entry symbols: loading it must fail with a clear error.
extern "C" __attribute__((visibility("default"))) int something_else() {
  return 1;
}
