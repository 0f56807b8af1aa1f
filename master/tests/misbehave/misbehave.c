/* A Co-Simulation FMU that misbehaves on purpose, for the master's tests
 * of the protocol (master/tests/protocol.rs). FMI 2.0, or FMI 3.0 with
 * -DFMI3. One output `y` (value reference 0, the time) and four Integer
 * parameters that choose what goes wrong:
 *
 *   vr 1 `fatal_at`: doStep number n (from 1) returns Fatal;
 *   vr 2 `error_at`: doStep number n returns Error;
 *   vr 3 `early_at`: doStep number n returns early (FMI 3.0), halfway;
 *   vr 4 `sleep_ms`: every doStep sleeps this long (a run to interrupt);
 *   vr 5 `terminate_status`: what Terminate returns (0 = OK).
 *
 * 0 means never. Every call is appended to the file that the environment
 * variable MISBEHAVE_LOG names, as "<instance> <function>", so that a test
 * can count them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef FMI3
#include "fmi3Functions.h"
typedef fmi3Status Status;
typedef fmi3Instance Instance;
#define OK fmi3OK
#define ERROR fmi3Error
#define FATAL fmi3Fatal
#else
#include "fmi2Functions.h"
typedef fmi2Status Status;
typedef fmi2Component Instance;
#define OK fmi2OK
#define ERROR fmi2Error
#define FATAL fmi2Fatal
#endif

typedef struct {
    char name[64];
    double time;
    int params[6];
    int steps;
} Model;

static void note(const Model *m, const char *call) {
    const char *path = getenv("MISBEHAVE_LOG");
    if (!path) return;
    FILE *f = fopen(path, "a");
    if (!f) return;
    fprintf(f, "%s %s\n", m ? m->name : "?", call);
    fclose(f);
}

static Instance make(const char *name) {
    Model *m = calloc(1, sizeof(Model));
    if (!m) return NULL;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "");
    note(m, "Instantiate");
    return m;
}

static Status get_reals(Model *m, const unsigned int *vr, size_t n, double *v) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return ERROR;
        v[i] = m->time;
    }
    return OK;
}

static Status ints(Model *m, const unsigned int *vr, size_t n, int *get, const int *set) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < 1 || vr[i] > 5) return ERROR;
        if (get) get[i] = m->params[vr[i]];
        else m->params[vr[i]] = set[i];
    }
    return OK;
}

static Status step(Model *m, double t, double h, int *early, double *last) {
    note(m, "DoStep");
    m->steps++;
    if (m->params[4] > 0) {
        struct timespec ts = {m->params[4] / 1000, (m->params[4] % 1000) * 1000000L};
        nanosleep(&ts, NULL);
    }
    if (m->steps == m->params[1]) return FATAL;
    if (m->steps == m->params[2]) return ERROR;
    if (m->steps == m->params[3]) {
        *early = 1;
        m->time = t + h / 2;
        *last = m->time;
        return OK;
    }
    m->time = t + h;
    *last = m->time;
    return OK;
}

#define LOGGED(call) note((Model *)c, call)

#ifdef FMI3

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early,
                                         const fmi3ValueReference req[], size_t n_req, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback upd) {
    return make(name);
}
void fmi3FreeInstance(fmi3Instance c) { LOGGED("FreeInstance"); free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean a, fmi3Float64 b, fmi3Float64 start,
                                       fmi3Boolean d, fmi3Float64 e) {
    LOGGED("EnterInitializationMode");
    ((Model *)c)->time = start;
    return OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { LOGGED("ExitInitializationMode"); return OK; }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { LOGGED("EnterConfigurationMode"); return OK; }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { LOGGED("ExitConfigurationMode"); return OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { LOGGED("Terminate"); return (fmi3Status)((Model *)c)->params[5]; }
fmi3Status fmi3Reset(fmi3Instance c) { LOGGED("Reset"); return OK; }
fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    LOGGED("GetFloat64");
    return get_reals((Model *)c, vr, n, v);
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
    LOGGED("GetInt32");
    return ints((Model *)c, vr, n, v, NULL);
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t nv) {
    LOGGED("SetInt32");
    return ints((Model *)c, vr, n, NULL, v);
}
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_set, fmi3Boolean *event,
                      fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
    int e = 0;
    *event = 0;
    *terminate = 0;
    fmi3Status s = step((Model *)c, t, h, &e, last);
    *early = e;
    return s;
}
#define REFUSE(f, args) fmi3Status f args { LOGGED(#f); return fmi3Error; }
REFUSE(fmi3GetFloat32, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float32 v[], size_t nv))
REFUSE(fmi3GetInt8, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int8 v[], size_t nv))
REFUSE(fmi3GetUInt8, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt8 v[], size_t nv))
REFUSE(fmi3GetInt16, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int16 v[], size_t nv))
REFUSE(fmi3GetUInt16, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt16 v[], size_t nv))
REFUSE(fmi3GetUInt32, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt32 v[], size_t nv))
REFUSE(fmi3GetInt64, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 v[], size_t nv))
REFUSE(fmi3GetUInt64, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 v[], size_t nv))
REFUSE(fmi3GetBoolean, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean v[], size_t nv))
REFUSE(fmi3GetString, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3String v[], size_t nv))
REFUSE(fmi3GetBinary, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, size_t s[], fmi3Binary v[], size_t nv))
REFUSE(fmi3SetFloat32, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float32 v[], size_t nv))
REFUSE(fmi3SetFloat64, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv))
REFUSE(fmi3SetInt8, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int8 v[], size_t nv))
REFUSE(fmi3SetUInt8, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt8 v[], size_t nv))
REFUSE(fmi3SetInt16, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int16 v[], size_t nv))
REFUSE(fmi3SetUInt16, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt16 v[], size_t nv))
REFUSE(fmi3SetUInt32, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt32 v[], size_t nv))
REFUSE(fmi3SetInt64, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int64 v[], size_t nv))
REFUSE(fmi3SetUInt64, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 v[], size_t nv))
REFUSE(fmi3SetBoolean, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean v[], size_t nv))
REFUSE(fmi3SetString, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3String v[], size_t nv))
REFUSE(fmi3SetBinary, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const size_t s[], const fmi3Binary v[], size_t nv))

#else

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *f, fmi2Boolean visible, fmi2Boolean logging) {
    return make(name);
}
void fmi2FreeInstance(fmi2Component c) { LOGGED("FreeInstance"); free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real start, fmi2Boolean d, fmi2Real e) {
    LOGGED("SetupExperiment");
    ((Model *)c)->time = start;
    return OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { LOGGED("EnterInitializationMode"); return OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { LOGGED("ExitInitializationMode"); return OK; }
fmi2Status fmi2Terminate(fmi2Component c) { LOGGED("Terminate"); return (fmi2Status)((Model *)c)->params[5]; }
fmi2Status fmi2Reset(fmi2Component c) { LOGGED("Reset"); return OK; }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    LOGGED("GetReal");
    return get_reals((Model *)c, vr, n, v);
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    LOGGED("GetInteger");
    return ints((Model *)c, vr, n, v, NULL);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    LOGGED("SetInteger");
    return ints((Model *)c, vr, n, NULL, v);
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set) {
    int early = 0;
    double last;
    return step((Model *)c, t, h, &early, &last);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { LOGGED("GetBooleanStatus"); return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { LOGGED("GetRealStatus"); return fmi2Discard; }
#define REFUSE(f, args) fmi2Status f args { LOGGED(#f); return fmi2Error; }
REFUSE(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]))
REFUSE(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]))
REFUSE(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]))
REFUSE(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]))
REFUSE(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]))

#endif
