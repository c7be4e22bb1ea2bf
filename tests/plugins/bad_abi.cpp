// A plugin library built against another ABI version: loading it must fail with a clear error.
extern "C" __attribute__((visibility("default"))) int auvlab_plugin_abi_version() {
  return 999;
}
extern "C" __attribute__((visibility("default"))) void auvlab_plugin_register(void*) {}
