/* A stand-in for bcryptprimitives.dll's ProcessPrng, which the Rust standard library imports
 * and Wine 8.0 (Debian 12) lacks: forwards to BCryptGenRandom. tests/python/test_win64.py
 * builds it into its temporary folder, next to the test program, so that Wine finds it first;
 * it is for testing under Wine only and never shipped (the test checks the FMU archive). */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    return BCryptGenRandom(NULL, data, (ULONG)len, BCRYPT_USE_SYSTEM_PREFERRED_RNG) == 0;
}
