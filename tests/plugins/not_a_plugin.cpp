// A shared object that exports nothing tseasl knows.
extern "C" int tseasl_unrelated_symbol() {
  return 7;
}
