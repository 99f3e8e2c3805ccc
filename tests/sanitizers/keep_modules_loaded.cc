// Linked into the CLI of the ASan+UBSan build only (tools/CMakeLists.txt, BIGRASP_SANITIZE=ON;
// docs/reliability.md, "Sanitizers").
//
// Open MPI loads its components (mca_*.so) with dlopen and unloads them in MPI_Finalize. Memory a
// component allocated and never freed is then reported by LeakSanitizer at exit with frames in
// "<unknown module>" (or in whatever library is mapped at the old address later), which a
// suppression cannot name. This dlclose, defined in the executable, takes precedence over libc's
// for every library of the process: modules stay mapped, their leaks are symbolised, and
// tests/sanitizers/lsan.supp suppresses those of Open MPI (by module name) while a leak in
// bigrasp's own code still fails the run. The CLI itself never unloads a module.
extern "C" int dlclose(void* /*handle*/) { return 0; }
