/*
 * run_unit.c - drive one grit unit of an unpacked FMU through its C ABI, the
 * way a C importer would: dlopen the library, dlsym the functions (with the
 * fmi2XxxTYPE types of coupling/include/grit_fmi2.h), then
 *
 *   1. fmi2Instantiate with a wrong GUID must return NULL (and log why);
 *   2. fmi2Instantiate with the right GUID, fmi2SetupExperiment(start 0),
 *      enter/exit initialisation, one fmi2DoStep(0, h), fmi2GetReal of value
 *      reference 0 (`time`) must give h (relative 1e-12; the unit's clock
 *      adds up its sub-steps, so with h = n dt, n > 1, it may differ from h
 *      in the last bits), and fmi2GetRealStatus(fmi2LastSuccessfulTime) must
 *      give the end of the step, 0 + h, exactly;
 *   3. fmi2Terminate, fmi2FreeInstance.
 *
 * usage: run_unit FMU_DIR GUID H [MODEL_IDENTIFIER]
 *   FMU_DIR           the unpacked FMU (binaries/linux64/<id>.so, resources/)
 *   GUID              the fmuGUID of its modelDescription.xml
 *   H                 the communication step
 *   MODEL_IDENTIFIER  default grit_mechanical
 *
 * Prints every logger message ("log: ...") and, on success, a line
 * "time = <17 digits> h = <17 digits> exact = <0|1> last_successful_time = <17 digits>";
 * exits 0 on success,
 * 1 on a failed check, 2 on a usage or loading error.
 *
 * Built by tests/python/test_fmi.py: cc -std=c11 -Wall -Wextra -Werror
 *   -I coupling/include tests/c/run_unit.c -ldl
 */
#define _XOPEN_SOURCE 700
#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grit_fmi2.h"

/* Logger calls seen, and how many of them were errors. */
typedef struct {
    int messages;
    int errors;
} LogCount;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    LogCount *count = (LogCount *)env;
    if (count) {
        count->messages++;
        if (status == fmi2Error || status == fmi2Fatal)
            count->errors++;
    }
    printf("log: [%s] status %d category %s: ", instance ? instance : "(null)", (int)status,
           category ? category : "(null)");
    /* grit doubles every '%' and passes no arguments: a printf format */
    va_list args;
    va_start(args, message);
    vprintf(message ? message : "(null)", args);
    va_end(args);
    printf("\n");
    fflush(stdout);
}

static void *symbol(void *lib, const char *name)
{
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "run_unit: dlsym(%s): %s\n", name, dlerror());
        exit(2);
    }
    return p;
}

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "run_unit: check failed: %s: ", #cond);                              \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            return 1;                                                                              \
        }                                                                                          \
    } while (0)

int main(int argc, char **argv)
{
    if (argc < 4 || argc > 5) {
        fprintf(stderr, "usage: %s FMU_DIR GUID H [MODEL_IDENTIFIER]\n", argv[0]);
        return 2;
    }
    const char *identifier = argc == 5 ? argv[4] : "grit_mechanical";
    char dir[PATH_MAX];
    if (!realpath(argv[1], dir)) {
        perror(argv[1]);
        return 2;
    }
    char *end = NULL;
    double h = strtod(argv[3], &end);
    if (end == argv[3] || *end != '\0' || !(h > 0.0)) {
        fprintf(stderr, "run_unit: H must be a number > 0, got %s\n", argv[3]);
        return 2;
    }

    char library[PATH_MAX + 64], resources[PATH_MAX + 64];
    snprintf(library, sizeof library, "%s/binaries/linux64/%s.so", dir, identifier);
    snprintf(resources, sizeof resources, "file://%s/resources", dir);

    void *lib = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "run_unit: dlopen(%s): %s\n", library, dlerror());
        return 2;
    }
    fmi2GetVersionTYPE *getVersion = (fmi2GetVersionTYPE *)symbol(lib, "fmi2GetVersion");
    fmi2GetTypesPlatformTYPE *getTypesPlatform =
        (fmi2GetTypesPlatformTYPE *)symbol(lib, "fmi2GetTypesPlatform");
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)symbol(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setupExperiment =
        (fmi2SetupExperimentTYPE *)symbol(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enterInitializationMode =
        (fmi2EnterInitializationModeTYPE *)symbol(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *exitInitializationMode =
        (fmi2ExitInitializationModeTYPE *)symbol(lib, "fmi2ExitInitializationMode");
    fmi2DoStepTYPE *doStep = (fmi2DoStepTYPE *)symbol(lib, "fmi2DoStep");
    fmi2GetRealTYPE *getReal = (fmi2GetRealTYPE *)symbol(lib, "fmi2GetReal");
    fmi2GetRealStatusTYPE *getRealStatus =
        (fmi2GetRealStatusTYPE *)symbol(lib, "fmi2GetRealStatus");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)symbol(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *freeInstance = (fmi2FreeInstanceTYPE *)symbol(lib, "fmi2FreeInstance");

    printf("version %s, platform %s\n", getVersion(), getTypesPlatform());
    CHECK(strcmp(getVersion(), fmi2Version) == 0, "fmi2GetVersion gave %s", getVersion());
    CHECK(strcmp(getTypesPlatform(), fmi2TypesPlatform) == 0, "fmi2GetTypesPlatform gave %s",
          getTypesPlatform());

    LogCount count = {0, 0};
    const fmi2CallbackFunctions callbacks = {
        .logger = logger,
        .allocateMemory = NULL,
        .freeMemory = NULL,
        .stepFinished = NULL,
        .componentEnvironment = &count,
    };

    /* 1. a wrong GUID is refused, with a message */
    fmi2Component wrong = instantiate("wrong_guid", fmi2CoSimulation,
                                      "{00000000-0000-0000-0000-000000000000}", resources,
                                      &callbacks, fmi2False, fmi2False);
    CHECK(wrong == NULL, "fmi2Instantiate accepted a wrong GUID");
    CHECK(count.errors >= 1, "no error message for the wrong GUID (%d messages)", count.messages);
    printf("wrong GUID: NULL, %d error message(s)\n", count.errors);
    int errors_before = count.errors;

    /* 2. the right GUID: one step */
    fmi2Component c = instantiate("unit", fmi2CoSimulation, argv[2], resources, &callbacks,
                                  fmi2False, fmi2False);
    CHECK(c != NULL, "fmi2Instantiate(%s, %s) returned NULL", argv[2], resources);
    CHECK(setupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK,
          "fmi2SetupExperiment");
    CHECK(enterInitializationMode(c) == fmi2OK, "fmi2EnterInitializationMode");
    CHECK(exitInitializationMode(c) == fmi2OK, "fmi2ExitInitializationMode");
    CHECK(doStep(c, 0.0, h, fmi2True) == fmi2OK, "fmi2DoStep(0, %.17g)", h);

    const fmi2ValueReference time_vr[1] = {0};
    fmi2Real t = -1.0;
    CHECK(getReal(c, time_vr, 1, &t) == fmi2OK, "fmi2GetReal(time)");
    fmi2Real last = -1.0;
    CHECK(getRealStatus(c, fmi2LastSuccessfulTime, &last) == fmi2OK,
          "fmi2GetRealStatus(fmi2LastSuccessfulTime)");
    CHECK(fabs(t - h) <= 1e-12 * h, "time after one step = %.17g, h = %.17g", t, h);
    CHECK(last == 0.0 + h, "fmi2LastSuccessfulTime = %.17g, h = %.17g", last, h);

    CHECK(terminate(c) == fmi2OK, "fmi2Terminate");
    freeInstance(c);
    CHECK(count.errors == errors_before, "%d error message(s) from the good instance",
          count.errors - errors_before);
    dlclose(lib);

    printf("time = %.17g h = %.17g exact = %d last_successful_time = %.17g\n", t, h, t == h,
           last);
    return 0;
}
