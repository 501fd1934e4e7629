/*
 * FMI 2.0 logger shim.
 *
 * fmi2CallbackLogger is variadic: (componentEnvironment, instanceName,
 * status, category, message, ...). This file formats the message with
 * vsnprintf and hands the result to a fixed-arity sink supplied by the
 * importer through the component environment.
 *
 * It also provides the allocateMemory/freeMemory callbacks (calloc/free).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void (*skytop_log_sink)(void *user, const char *instance, int status,
                                const char *category, const char *message);

/* The component environment the importer passes to fmi2Instantiate. */
typedef struct {
    skytop_log_sink sink;
    void *user;
} skytop_logger_env;

void skytop_logger(void *env, const char *instance, int status,
                   const char *category, const char *message, ...) {
    skytop_logger_env *e = (skytop_logger_env *)env;
    char small[1024];
    char *buf = small;
    int n;
    va_list ap;

    if (e == NULL || e->sink == NULL) {
        return;
    }
    if (message == NULL) {
        e->sink(e->user, instance, status, category, "");
        return;
    }

    va_start(ap, message);
    n = vsnprintf(small, sizeof small, message, ap);
    va_end(ap);
    if (n < 0) {
        /* Formatting failed: pass the raw format string on. */
        e->sink(e->user, instance, status, category, message);
        return;
    }
    if ((size_t)n >= sizeof small) {
        char *big = (char *)malloc((size_t)n + 1);
        if (big != NULL) {
            va_start(ap, message);
            vsnprintf(big, (size_t)n + 1, message, ap);
            va_end(ap);
            buf = big;
        }
        /* else: keep the truncated message in `small`. */
    }
    e->sink(e->user, instance, status, category, buf);
    if (buf != small) {
        free(buf);
    }
}

void *skytop_calloc(size_t nobj, size_t size) {
    return calloc(nobj, size);
}

void skytop_free(void *obj) {
    free(obj);
}
