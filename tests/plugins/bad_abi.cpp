// A plugin library built against another auvlab (another version and headers): loading it must fail
// with a clear error naming both ABI tags.
extern "C" __attribute__((visibility("default"))) const char* auvlab_plugin_abi_tag() {
  return "auvlab 0.0.9; headers 0123456789abcdef; gcc 12.2.0; libstdc++ 12.20230528";
}
extern "C" __attribute__((visibility("default"))) void auvlab_plugin_register(void*) {}
