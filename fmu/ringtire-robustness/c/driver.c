/* A simulator in miniature: loads RingTire.so with dlopen, as an FMI importer does, and runs
 *   1. CYCLES instantiate / initialise / step / (every 10th: FMU-state round trip) / free cycles,
 *   2. 1000 FMU-state get / serialise / deserialise / set / free cycles on one instance,
 *   3. the error paths: bad parameters, bad calls, corrupt states, each followed by fmi2Reset,
 * then prints the heap in use (glibc mallinfo2) per instance and after everything is freed.
 * Run it with GLIBC_TUNABLES=glibc.malloc.tcache_count=0:glibc.malloc.mxfast=0 for exact
 * figures: otherwise glibc's per-thread caches count freed chunks as in use.
 *
 * Usage: driver RingTire.so GUID CYCLES
 * Exit status 0 when every call returned what it should; the heap figures are printed as
 * "heap <what> <bytes>" lines for the test (tests/memory.rs) to read. Run under
 * `valgrind --leak-check=full` for the leak check (mallinfo2 then reports valgrind's heap). */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <malloc.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef void (*fmi2CallbackLogger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

enum { fmi2OK = 0, fmi2Warning = 1, fmi2Discard = 2, fmi2Error = 3, fmi2Fatal = 4 };

/* Value references of the RingTire variable table (fmu/ringtire/src/variables.rs). */
enum { VR_K_R = 6, VR_LOAD = 10, VR_BASE_FZ = 21, VR_HUB_FZ = 31, VR_NODES = 50 };

static fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int,
                                    int);
static void (*FreeInstance)(fmi2Component);
static fmi2Status (*SetupExperiment)(fmi2Component, int, double, double, int, double);
static fmi2Status (*EnterInitializationMode)(fmi2Component);
static fmi2Status (*ExitInitializationMode)(fmi2Component);
static fmi2Status (*Terminate)(fmi2Component);
static fmi2Status (*Reset)(fmi2Component);
static fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
static fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
static fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
static fmi2Status (*DoStep)(fmi2Component, double, double, int);
static fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
static fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
static fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
static fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, char *, size_t);
static fmi2Status (*DeSerializeFMUstate)(fmi2Component, const char *, size_t, fmi2FMUstate *);

static const char *guid;
static long messages, errors_logged, failures;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    char text[4096];
    va_list ap;
    (void)env;
    (void)name;
    (void)category;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    messages++;
    if (status >= fmi2Error) errors_logged++;
    if (getenv("DRIVER_VERBOSE")) fprintf(stderr, "[%d] %s\n", status, text);
}

static const fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};

#define EXPECT(call, want)                                                                               \
    do {                                                                                                 \
        fmi2Status s_ = (call);                                                                          \
        if (s_ != (want)) {                                                                              \
            fprintf(stderr, "driver.c:%d: %s returned %d, expected %d\n", __LINE__, #call, s_, (want)); \
            failures++;                                                                                  \
        }                                                                                                \
    } while (0)

static void *sym(void *so, const char *name) {
    void *p = dlsym(so, name);
    if (p == NULL) {
        fprintf(stderr, "driver: %s not exported: %s\n", name, dlerror());
        exit(2);
    }
    return p;
}

static size_t heap(void) { return mallinfo2().uordblks; }

/* Instantiates and initialises with `nodes` nodes. */
static fmi2Component ready(const char *name, int nodes) {
    fmi2Component c = Instantiate(name, 1, guid, "file:///nowhere", &callbacks, 0, 0);
    fmi2ValueReference vr = VR_NODES;
    if (c == NULL) {
        fprintf(stderr, "driver: fmi2Instantiate failed\n");
        exit(1);
    }
    EXPECT(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
    EXPECT(EnterInitializationMode(c), fmi2OK);
    EXPECT(SetInteger(c, &vr, 1, &nodes), fmi2OK);
    EXPECT(ExitInitializationMode(c), fmi2OK);
    return c;
}

static void steps(fmi2Component c, double *t, int n) {
    fmi2ValueReference in = VR_BASE_FZ, out = VR_HUB_FZ;
    for (int k = 0; k < n; k++) {
        double f = 100.0 * sin(2.0 * M_PI * 150.0 * (*t + 1e-4)), y = 0.0;
        EXPECT(SetReal(c, &in, 1, &f), fmi2OK);
        EXPECT(DoStep(c, *t, 1e-4, 1), fmi2OK);
        EXPECT(GetReal(c, &out, 1, &y), fmi2OK);
        if (!isfinite(y)) failures++;
        *t += 1e-4;
    }
}

/* get, serialise, deserialise, set, free: both states freed. */
static void state_round_trip(fmi2Component c) {
    fmi2FMUstate s = NULL, d = NULL;
    size_t n = 0;
    char *buf;
    EXPECT(GetFMUstate(c, &s), fmi2OK);
    EXPECT(SerializedFMUstateSize(c, s, &n), fmi2OK);
    buf = malloc(n);
    EXPECT(SerializeFMUstate(c, s, buf, n), fmi2OK);
    EXPECT(DeSerializeFMUstate(c, buf, n, &d), fmi2OK);
    EXPECT(SetFMUstate(c, d), fmi2OK);
    EXPECT(FreeFMUstate(c, &s), fmi2OK);
    EXPECT(FreeFMUstate(c, &d), fmi2OK);
    if (s != NULL || d != NULL) failures++;
    free(buf);
}

int main(int argc, char **argv) {
    void *so;
    long cycles;
    size_t base, one128, one1024;
    double t;
    if (argc != 4) {
        fprintf(stderr, "usage: driver RingTire.so GUID CYCLES\n");
        return 2;
    }
    guid = argv[2];
    cycles = atol(argv[3]);
    so = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (so == NULL) {
        fprintf(stderr, "driver: dlopen: %s\n", dlerror());
        return 2;
    }
    *(void **)&Instantiate = sym(so, "fmi2Instantiate");
    *(void **)&FreeInstance = sym(so, "fmi2FreeInstance");
    *(void **)&SetupExperiment = sym(so, "fmi2SetupExperiment");
    *(void **)&EnterInitializationMode = sym(so, "fmi2EnterInitializationMode");
    *(void **)&ExitInitializationMode = sym(so, "fmi2ExitInitializationMode");
    *(void **)&Terminate = sym(so, "fmi2Terminate");
    *(void **)&Reset = sym(so, "fmi2Reset");
    *(void **)&SetReal = sym(so, "fmi2SetReal");
    *(void **)&GetReal = sym(so, "fmi2GetReal");
    *(void **)&SetInteger = sym(so, "fmi2SetInteger");
    *(void **)&DoStep = sym(so, "fmi2DoStep");
    *(void **)&GetFMUstate = sym(so, "fmi2GetFMUstate");
    *(void **)&SetFMUstate = sym(so, "fmi2SetFMUstate");
    *(void **)&FreeFMUstate = sym(so, "fmi2FreeFMUstate");
    *(void **)&SerializedFMUstateSize = sym(so, "fmi2SerializedFMUstateSize");
    *(void **)&SerializeFMUstate = sym(so, "fmi2SerializeFMUstate");
    *(void **)&DeSerializeFMUstate = sym(so, "fmi2DeSerializeFMUstate");

    /* stdout's buffer is allocated by the first printf: before the baseline. */
    printf("driver: %s, %ld cycles\n", argv[1], cycles);
    /* A first instance warms up whatever the C and Rust runtimes set up once per process. */
    {
        fmi2Component c = ready("warm-up", 16);
        t = 0.0;
        steps(c, &t, 5);
        FreeInstance(c);
    }
    base = heap();

    /* Memory per instance: the default 128 nodes and 1024 nodes, initialised and stepped. */
    {
        fmi2Component c = ready("n128", 128);
        t = 0.0;
        steps(c, &t, 20);
        one128 = heap() - base;
        FreeInstance(c);
        c = ready("n1024", 1024);
        t = 0.0;
        steps(c, &t, 20);
        one1024 = heap() - base;
        FreeInstance(c);
    }
    printf("heap per-instance-128 %zu\n", one128);
    printf("heap per-instance-1024 %zu\n", one1024);
    printf("heap after-free-single %zu\n", heap() - base);

    /* 1. Life cycles. */
    for (long i = 0; i < cycles; i++) {
        char name[32];
        fmi2Component c;
        snprintf(name, sizeof name, "cycle%ld", i);
        c = ready(name, 16);
        t = 0.0;
        steps(c, &t, 10);
        if (i % 10 == 0) state_round_trip(c);
        if (i % 2 == 0) EXPECT(Terminate(c), fmi2OK);
        FreeInstance(c);
    }
    printf("heap after-cycles %zu\n", heap() - base);

    /* 2. FMU-state cycles on one instance, plus states left for fmi2FreeInstance to free. */
    {
        fmi2Component c = ready("states", 16);
        fmi2FMUstate kept[16];
        t = 0.0;
        steps(c, &t, 10);
        for (int i = 0; i < 1000; i++) {
            state_round_trip(c);
            steps(c, &t, 1);
        }
        for (int i = 0; i < 16; i++) {
            kept[i] = NULL;
            EXPECT(GetFMUstate(c, &kept[i]), fmi2OK);
        }
        FreeInstance(c); /* frees the 16 states it still owns */
    }
    printf("heap after-states %zu\n", heap() - base);

    /* 3. Error paths, each followed by a reset and a good initialisation. */
    {
        fmi2Component c = Instantiate("errors", 1, guid, NULL, &callbacks, 0, 1);
        fmi2ValueReference kr = VR_K_R, load = VR_LOAD, nodes = VR_NODES;
        double bad[] = {NAN, INFINITY, -1.0, 1e300};
        int sixteen = 16;
        char garbage[64];
        fmi2FMUstate s = NULL;
        memset(garbage, 0x5a, sizeof garbage);
        for (int i = 0; i < 40; i++) {
            EXPECT(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            EXPECT(EnterInitializationMode(c), fmi2OK);
            EXPECT(SetInteger(c, &nodes, 1, &sixteen), fmi2OK);
            EXPECT(SetReal(c, &kr, 1, &bad[i % 4]), fmi2Error);
            EXPECT(Reset(c), fmi2OK);
            EXPECT(SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
            EXPECT(EnterInitializationMode(c), fmi2OK);
            EXPECT(SetInteger(c, &nodes, 1, &sixteen), fmi2OK);
            {
                double huge = 1e8; /* Newton fails: a long error message */
                EXPECT(SetReal(c, &load, 1, &huge), fmi2OK);
            }
            EXPECT(ExitInitializationMode(c), fmi2Error);
            EXPECT(DeSerializeFMUstate(c, garbage, sizeof garbage, &s), fmi2Error);
            EXPECT(DoStep(c, 0.0, 1e-4, 1), fmi2Error); /* illegal in the Error state */
            EXPECT(Reset(c), fmi2OK);
        }
        FreeInstance(c);
    }
    printf("heap after-errors %zu\n", heap() - base);
    printf("messages %ld errors-logged %ld failures %ld\n", messages, errors_logged, failures);
    dlclose(so);
    return failures == 0 ? 0 : 1;
}
