/* Runs RingTire or QuarterCar as a simulator does (dlopen, or LoadLibrary on Windows; the FMI 2.0
 * calling sequence) and prints two outputs, for tests/python/test_glibc.py and test_win64.py: the
 * same program runs under the host's glibc, under Debian 11's (its loader and C library) and,
 * compiled by mingw, under Wine with the win64 DLL, and the numbers must agree.
 *
 * Usage: run_fmu LIBRARY GUID MODE   a run of 0.2 s at h = 1e-4 s with the default parameters,
 *                                    printing "t y1 y2" every step (%.17g); MODE:
 *          default                   RingTire unforced: y = hubFx, hubFz
 *          forced                    RingTire, baseFz = 100 sin(2 pi 150 t) N: y = hubFx, hubFz
 *          quarter-car               QuarterCar, hubFz = 3000 + 500 sin(2 pi 10 t) N: y = hubZ, bodyZ
 *        run_fmu LIBRARY GUID misuse  RingTire's error paths: a wrong GUID, NULL pointers, a NaN
 *                                    input, h <= 0, each answered by fmi2Error with a message
 *                                    (prints one line per case)
 *        run_fmu LIBRARY load        dlopen and fmi2GetVersion only (any FMU)
 * The first line names the C library the program runs on ("glibc 2.31", "windows").
 * Exit status 0 when every call returned fmi2OK. */
#define _GNU_SOURCE
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#define open_library(path) ((void *)LoadLibraryA(path))
#define library_symbol(so, name) ((void *)GetProcAddress((HMODULE)(so), name))
static const char *library_error(void) { return "LoadLibrary / GetProcAddress failed"; }
static const char *c_library(void) { return "windows"; }
#else
#include <dlfcn.h>
#include <gnu/libc-version.h>
#define open_library(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define library_symbol(so, name) dlsym(so, name)
static const char *library_error(void) { return dlerror(); }
static const char *c_library(void) {
    static char text[64];
    snprintf(text, sizeof text, "glibc %s", gnu_get_libc_version());
    return text;
}
#endif

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

/* Value references of the variable tables (fmu/ringtire/src/variables.rs,
 * fmu/quarter-car/src/variables.rs). */
enum { VR_BASE_FZ = 21, VR_HUB_FX = 30, VR_HUB_FZ = 31 };
enum { QC_HUB_FZ = 10, QC_HUB_Z = 20, QC_BODY_Z = 21 };

static long errors_logged;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    (void)env;
    (void)name;
    (void)category;
    if (status >= 3 && message != NULL && message[0] != 0) errors_logged++;
    if (status > 1 && getenv("RUN_FMU_VERBOSE")) fprintf(stderr, "run_fmu: FMU message (status %d): %s\n", status, message);
}

static void *sym(void *so, const char *name) {
    void *p = library_symbol(so, name);
    if (p == NULL) {
        fprintf(stderr, "run_fmu: %s not exported: %s\n", name, library_error());
        exit(2);
    }
    return p;
}

#define CHECK(call)                                                           \
    do {                                                                      \
        if ((call) != 0) {                                                    \
            fprintf(stderr, "run_fmu: %s did not return fmi2OK\n", #call);   \
            return 1;                                                         \
        }                                                                     \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: run_fmu LIBRARY GUID default|forced | run_fmu LIBRARY load\n");
        return 2;
    }
    printf("%s\n", c_library());
    void *so = open_library(argv[1]);
    if (so == NULL) {
        fprintf(stderr, "run_fmu: cannot load %s: %s\n", argv[1], library_error());
        return 3;
    }
    const char *(*GetVersion)(void) = (const char *(*)(void))sym(so, "fmi2GetVersion");
    if (strcmp(argv[2], "load") == 0) {
        printf("fmi2GetVersion %s\n", GetVersion());
        return 0;
    }
    if (argc != 4) return 2;
    int forced = strcmp(argv[3], "forced") == 0, quarter = strcmp(argv[3], "quarter-car") == 0;
    int misuse = strcmp(argv[3], "misuse") == 0;
    if (!forced && !quarter && !misuse && strcmp(argv[3], "default") != 0) {
        fprintf(stderr, "run_fmu: unknown mode %s\n", argv[3]);
        return 2;
    }
    fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int,
                                 int) = sym(so, "fmi2Instantiate");
    fmi2Status (*SetupExperiment)(fmi2Component, int, double, double, int, double) = sym(so, "fmi2SetupExperiment");
    fmi2Status (*Enter)(fmi2Component) = sym(so, "fmi2EnterInitializationMode");
    fmi2Status (*Exit)(fmi2Component) = sym(so, "fmi2ExitInitializationMode");
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *) = sym(so, "fmi2SetReal");
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *) = sym(so, "fmi2GetReal");
    fmi2Status (*DoStep)(fmi2Component, double, double, int) = sym(so, "fmi2DoStep");
    fmi2Status (*Terminate)(fmi2Component) = sym(so, "fmi2Terminate");
    void (*FreeInstance)(fmi2Component) = sym(so, "fmi2FreeInstance");
    static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    if (misuse) {
        /* Each case: the status it must return, fmi2Error (3), with a message logged. */
        long before = errors_logged;
        fmi2Component wrong = Instantiate("wrong", 1, "{not-the-guid}", "file:///nowhere", &callbacks, 0, 0);
        printf("wrong GUID: %s, message %s\n", wrong == NULL ? "NULL" : "an instance", errors_logged > before ? "yes" : "no");
        fmi2Component m = Instantiate("misuse", 1, argv[2], "file:///nowhere", &callbacks, 0, 0);
        if (m == NULL) return 1;
        CHECK(SetupExperiment(m, 0, 0.0, 0.0, 0, 0.0));
        CHECK(Enter(m));
        CHECK(Exit(m));
        const fmi2ValueReference vr = VR_BASE_FZ;
        const double nan = NAN, one = 1.0;
        double y = 0.0;
        before = errors_logged;
        fmi2Status s = SetReal(m, &vr, 1, &nan);
        printf("NaN input: status %d, message %s\n", s, errors_logged > before ? "yes" : "no");
        before = errors_logged;
        s = SetReal(m, NULL, 1, &one);
        printf("NULL value references: status %d, message %s\n", s, errors_logged > before ? "yes" : "no");
        before = errors_logged;
        s = GetReal(m, &vr, 1, NULL);
        printf("NULL values: status %d, message %s\n", s, errors_logged > before ? "yes" : "no");
        before = errors_logged;
        s = DoStep(m, 0.0, 0.0, 1);
        printf("h = 0: status %d, message %s\n", s, errors_logged > before ? "yes" : "no");
        before = errors_logged;
        s = DoStep(m, 0.0, -1e-4, 1);
        printf("h < 0: status %d, message %s\n", s, errors_logged > before ? "yes" : "no");
        (void)y;
        FreeInstance(m);
        return 0;
    }
    fmi2Component c = Instantiate("run", 1, argv[2], "file:///nowhere", &callbacks, 0, 0);
    if (c == NULL) {
        fprintf(stderr, "run_fmu: fmi2Instantiate failed\n");
        return 1;
    }
    CHECK(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
    CHECK(Enter(c));
    CHECK(Exit(c));
    const fmi2ValueReference in = quarter ? QC_HUB_FZ : VR_BASE_FZ;
    const fmi2ValueReference out[2] = {quarter ? QC_HUB_Z : VR_HUB_FX, quarter ? QC_BODY_Z : VR_HUB_FZ};
    const double h = 1e-4;
    for (int k = 0; k <= 2000; k++) {
        double t = k * h, y[2];
        if (forced || quarter) {
            double f = forced ? 100.0 * sin(2.0 * M_PI * 150.0 * t) : 3000.0 + 500.0 * sin(2.0 * M_PI * 10.0 * t);
            CHECK(SetReal(c, &in, 1, &f));
        }
        CHECK(GetReal(c, out, 2, y));
        printf("%.17g %.17g %.17g\n", t, y[0], y[1]);
        if (k < 2000) CHECK(DoStep(c, t, h, 1));
    }
    CHECK(Terminate(c));
    FreeInstance(c);
    return 0;
}
