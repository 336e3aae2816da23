/* descent.fmu's binary: a thin FMI 2.0 front over pythonfmu 0.7.0's export library.
 *
 * pythonfmu turns every Python exception into fmi2Fatal, so descent.fmu could not answer a bad
 * parameter with fmi2Error (as the Modelica Reference FMUs and our component FMUs do).  This
 * library exports the FMI 2.0 Co-Simulation functions and forwards each to the pythonfmu library
 * beside it (DescentCosimPython.so / .dll, loaded from this library's own folder).  The Python
 * slave calls descent_flag_parameter_error() (ctypes) right before it fails its initialisation;
 * fmi2ExitInitializationMode then returns fmi2Error instead of pythonfmu's fmi2Fatal, and the
 * instance is marked failed: every later call on it but fmi2FreeInstance returns fmi2Error without
 * reaching pythonfmu (whose Python slave is gone after the exception).
 *
 * The touchdown: pythonfmu cannot end a step early (its fmi2Discard carries no time).  The slave
 * calls descent_touched_down(t) from the do_step that reached the ground; fmi2DoStep then returns
 * fmi2Discard, and for that instance fmi2GetBooleanStatus(fmi2Terminated) is true and
 * fmi2GetRealStatus(fmi2LastSuccessfulTime) is t (FMI 2.0.4 section 4.2.3), so that an importer
 * records the last point at the touchdown instant; every later fmi2DoStep returns fmi2Discard
 * (the slave's own answer).  Nothing else changes. */
#ifndef _WIN32
#define _GNU_SOURCE /* dladdr */
#endif
#include "fmi2Functions.h"

#include <stdio.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#define LIB_NAME "DescentCosimPython.dll"
#else
#include <dlfcn.h>
#define LIB_NAME "DescentCosimPython.so"
#endif

#define MAX_FAILED 64
static void *lib;
static int flagged;
static fmi2Component failed_instances[MAX_FAILED];
static int touched;             /* descent_touched_down() was called during the current fmi2DoStep */
static double touched_at;
static struct { fmi2Component c; double t; } landed[MAX_FAILED]; /* instances ended at touchdown t s */

static void *load(void) {
    char path[4096];
    char *slash;
#ifdef _WIN32
    HMODULE self = NULL;
    if (!GetModuleHandleExA(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCSTR)(void *)&load, &self) || !GetModuleFileNameA(self, path, sizeof path))
        return NULL;
    slash = strrchr(path, '\\');
#else
    Dl_info info;
    if (!dladdr((void *)&load, &info) || !info.dli_fname) return NULL;
    snprintf(path, sizeof path, "%s", info.dli_fname);
    slash = strrchr(path, '/');
#endif
    if (!slash || (size_t)(slash - path) + 1 + sizeof LIB_NAME > sizeof path) return NULL;
    memcpy(slash + 1, LIB_NAME, sizeof LIB_NAME);
#ifdef _WIN32
    return (void *)LoadLibraryA(path);
#else
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
}

static void *sym(const char *name) {
    if (!lib) lib = load();
    if (!lib) return NULL;
#ifdef _WIN32
    return (void *)GetProcAddress((HMODULE)lib, name);
#else
    return dlsym(lib, name);
#endif
}

static int failed(fmi2Component c) {
    int k;
    for (k = 0; k < MAX_FAILED; ++k)
        if (c && failed_instances[k] == c) return 1;
    return 0;
}

static void mark(fmi2Component c, int on) {
    int k;
    for (k = 0; k < MAX_FAILED; ++k)
        if (on ? failed_instances[k] == NULL : failed_instances[k] == c) {
            failed_instances[k] = on ? c : NULL;
            return;
        }
}

FMI2_Export void descent_flag_parameter_error(void) { flagged = 1; }
FMI2_Export void descent_touched_down(double t) { touched = 1; touched_at = t; }

/* the landed instance's slot, or -1; with add: a free slot taken for it (-1 if none is left) */
static int landed_slot(fmi2Component c, int add) {
    int k;
    for (k = 0; k < MAX_FAILED; ++k)
        if (c && landed[k].c == c) return k;
    if (add)
        for (k = 0; k < MAX_FAILED; ++k)
            if (!landed[k].c) { landed[k].c = c; return k; }
    return -1;
}

static void forget_landed(fmi2Component c) {
    int k = landed_slot(c, 0);
    if (k >= 0) landed[k].c = NULL;
}

/* forward a status function whose first argument is the instance */
#define FWD(NAME, PARAMS, ARGS)                                              \
    fmi2Status NAME PARAMS {                                                 \
        static NAME##TYPE *f;                                                \
        if (failed(c)) return fmi2Error;                                     \
        if (!f) f = (NAME##TYPE *)sym(#NAME);                                \
        return f ? f ARGS : fmi2Fatal;                                       \
    }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    fmi2InstantiateTYPE *f = (fmi2InstantiateTYPE *)sym("fmi2Instantiate");
    if (!f) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Fatal, "logStatusFatal",
                       "descent.fmu: cannot load " LIB_NAME " beside this library");
        return NULL;
    }
    return f(name, type, guid, resources, cb, visible, logging);
}

void fmi2FreeInstance(fmi2Component c) {
    fmi2FreeInstanceTYPE *f = (fmi2FreeInstanceTYPE *)sym("fmi2FreeInstance");
    mark(c, 0);
    forget_landed(c);
    if (f) f(c);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    static fmi2ExitInitializationModeTYPE *f;
    fmi2Status s;
    if (failed(c)) return fmi2Error;
    if (!f) f = (fmi2ExitInitializationModeTYPE *)sym("fmi2ExitInitializationMode");
    if (!f) return fmi2Fatal;
    flagged = 0;
    s = f(c);
    if (s == fmi2Fatal && flagged) { /* a bad parameter, logged by the slave: Error, not Fatal */
        mark(c, 1);
        s = fmi2Error;
    }
    flagged = 0;
    return s;
}

FWD(fmi2SetDebugLogging, (fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]), (c, on, n, cat))
FWD(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0, fmi2Boolean stop_on,
                          fmi2Real stop), (c, tol_on, tol, t0, stop_on, stop))
FWD(fmi2EnterInitializationMode, (fmi2Component c), (c))
FWD(fmi2Terminate, (fmi2Component c), (c))
fmi2Status fmi2Reset(fmi2Component c) {
    static fmi2ResetTYPE *f;
    if (failed(c)) return fmi2Error;
    if (!f) f = (fmi2ResetTYPE *)sym("fmi2Reset");
    forget_landed(c);
    return f ? f(c) : fmi2Fatal;
}
FWD(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (c, vr, n, v))
FWD(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (c, vr, n, v))
FWD(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (c, vr, n, v))
FWD(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (c, vr, n, v))
FWD(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (c, vr, n, v))
FWD(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]),
    (c, vr, n, v))
FWD(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]),
    (c, vr, n, v))
FWD(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]),
    (c, vr, n, v))
FWD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { /* back before the touchdown, maybe */
    static fmi2SetFMUstateTYPE *f;
    if (failed(c)) return fmi2Error;
    if (!f) f = (fmi2SetFMUstateTYPE *)sym("fmi2SetFMUstate");
    forget_landed(c);
    return f ? f(c, s) : fmi2Fatal;
}
FWD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (c, s))
FWD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (c, s, n))
FWD(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (c, s, b, n))
FWD(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s), (c, b, n, s))
FWD(fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                   const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]),
    (c, u, nu, z, nz, dv, dz))
FWD(fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                  const fmi2Integer order[], const fmi2Real v[]), (c, vr, n, order, v))
FWD(fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Integer order[], fmi2Real v[]), (c, vr, n, order, v))
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    static fmi2DoStepTYPE *f;
    fmi2Status s;
    int k;
    if (failed(c)) return fmi2Error;
    if (!f) f = (fmi2DoStepTYPE *)sym("fmi2DoStep");
    if (!f) return fmi2Fatal;
    touched = 0;
    s = f(c, t, h, no_prior);
    if (touched && (s == fmi2OK || s == fmi2Warning) && (k = landed_slot(c, 1)) >= 0) {
        landed[k].t = touched_at;
        s = fmi2Discard;
    }
    touched = 0;
    return s;
}
FWD(fmi2CancelStep, (fmi2Component c), (c))
FWD(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Status *v), (c, s, v))
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    static fmi2GetRealStatusTYPE *f;
    int k = landed_slot(c, 0);
    if (failed(c)) return fmi2Error;
    if (k >= 0 && s == fmi2LastSuccessfulTime && v) { *v = landed[k].t; return fmi2OK; }
    if (!f) f = (fmi2GetRealStatusTYPE *)sym("fmi2GetRealStatus");
    return f ? f(c, s, v) : fmi2Fatal;
}
FWD(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind s, fmi2Integer *v), (c, s, v))
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    static fmi2GetBooleanStatusTYPE *f;
    int k = landed_slot(c, 0);
    if (failed(c)) return fmi2Error;
    if (k >= 0 && s == fmi2Terminated && v) { *v = fmi2True; return fmi2OK; }
    if (!f) f = (fmi2GetBooleanStatusTYPE *)sym("fmi2GetBooleanStatus");
    return f ? f(c, s, v) : fmi2Fatal;
}
FWD(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind s, fmi2String *v), (c, s, v))
