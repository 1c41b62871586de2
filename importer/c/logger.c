/* The importer's logger, as a simulator written in C would have it: variadic, formatting the
 * message with vsnprintf (so a '%' that the FMU did not double would read an argument that is
 * not there, which the fuzzer's sanitizers and the tests' checks would catch), then handing the
 * formatted text to the Rust recorder behind `env`. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*rt_record_fn)(void *ctx, const char *instance_name, int status, const char *category,
                             const char *message);

/* Must match `Env` in src/ffi.rs. */
struct rt_env {
    rt_record_fn record;
    void *ctx;
};

void rt_logger(void *env, const char *instance_name, int status, const char *category, const char *message,
               ...) {
    struct rt_env *e = (struct rt_env *)env;
    char local[2048];
    char *text = local;
    va_list ap;
    int n;
    if (e == NULL || e->record == NULL) return;
    if (message == NULL) {
        e->record(e->ctx, instance_name, status, category, NULL);
        return;
    }
    va_start(ap, message);
    n = vsnprintf(local, sizeof local, message, ap);
    va_end(ap);
    if (n < 0) {
        e->record(e->ctx, instance_name, status, category, "(vsnprintf failed)");
        return;
    }
    if ((size_t)n >= sizeof local) {
        text = (char *)malloc((size_t)n + 1);
        if (text == NULL) {
            e->record(e->ctx, instance_name, status, category, local);
            return;
        }
        va_start(ap, message);
        vsnprintf(text, (size_t)n + 1, message, ap);
        va_end(ap);
    }
    e->record(e->ctx, instance_name, status, category, text);
    if (text != local) free(text);
}
