/* FMI 2.0 co-simulation entry points over the fixed-step plant (fmu_plant.h).
 *
 * The common and co-simulation functions of fmi2Functions.h; FMU states,
 * directional derivatives, input derivatives and asynchronous steps are not
 * supported (an error in the log, fmi2Error). Variables: Real and Integer
 * only. The FMU allocates with the C library, not the importer's callbacks
 * (canNotUseMemoryManagementFunctions). */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_plant.h"

typedef struct {
    fmu_plant *plant;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    char *name;
    double start_time;
} instance;

static void log_error(void *env, const char *message)
{
    const instance *in = env;
    if (!in->logger) return;
    /* the logger reads a printf format: a literal % is written %% */
    char text[1024];
    size_t at = 0;
    for (const char *s = message; *s && at + 2 < sizeof(text); s++) {
        if (*s == '%') text[at++] = '%';
        text[at++] = *s;
    }
    text[at] = '\0';
    in->logger(in->environment, in->name, fmi2Error, "logStatusError", text);
}

static fmi2Status status(int result)
{
    return result < 0 ? fmi2Error : fmi2OK;
}

static fmu_plant *plant(fmi2Component c)
{
    return ((instance *)c)->plant;
}

static fmi2Status unsupported(fmi2Component c, const char *function)
{
    if (!c) return fmi2Error;
    char message[160];
    strcpy(message, function);
    strcat(message, ": not supported by this FMU");
    return status(fmu_plant_refuse(plant(c), message));
}

static int hex_digit(char ch)
{
    return ch >= '0' && ch <= '9' ? ch - '0' : ch >= 'a' && ch <= 'f' ? ch - 'a' + 10
         : ch >= 'A' && ch <= 'F' ? ch - 'A' + 10 : -1;
}

/* The folder of a file URI (file:///path, file:/path, file://localhost/path),
 * percent-decoded; NULL if it is not one. */
static char *folder_of_uri(const char *uri)
{
    if (!uri || strncmp(uri, "file:", 5)) return NULL;
    const char *s = uri + 5;
    if (!strncmp(s, "///", 3)) s += 2;
    else if (!strncmp(s, "//localhost/", 12)) s += 11;
    else if (s[0] != '/' || s[1] == '/') return NULL;
    char *path = malloc(strlen(s) + 1), *out = path;
    if (!path) return NULL;
    for (; *s; s++) {
        int hi, lo;
        if (*s == '%' && (hi = hex_digit(s[1])) >= 0 && (lo = hex_digit(s[2])) >= 0) {
            *out++ = (char)(16 * hi + lo);
            s += 2;
        } else {
            *out++ = *s;
        }
    }
    *out = '\0';
    return path;
}

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)loggingOn; (void)nCategories; (void)categories;  /* errors are always logged */
    return c ? fmi2OK : fmi2Error;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    (void)visible; (void)loggingOn;
    instance *in = calloc(1, sizeof(instance));
    const char *name = instanceName ? instanceName : "";
    if (!in || !(in->name = malloc(strlen(name) + 1))) {
        free(in);
        return NULL;
    }
    strcpy(in->name, name);
    if (functions) {
        in->logger = functions->logger;
        in->environment = functions->componentEnvironment;
    }
    char *folder = folder_of_uri(fmuResourceLocation);
    if (fmuType != fmi2CoSimulation)
        log_error(in, "this FMU is for co-simulation only");
    else if (!folder)
        log_error(in, "the resource location must be a file URI (file:///...)");
    else
        in->plant = fmu_plant_new(fmuGUID, folder, log_error, in);
    free(folder);
    if (!in->plant) {
        free(in->name);
        free(in);
        return NULL;
    }
    return in;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (!c) return;
    fmu_plant_free(plant(c));
    free(((instance *)c)->name);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime)
{
    (void)toleranceDefined; (void)tolerance; (void)stopTimeDefined; (void)stopTime;
    if (!c) return fmi2Error;
    ((instance *)c)->start_time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return c ? status(fmu_plant_enter_initialization(plant(c), ((instance *)c)->start_time))
             : fmi2Error;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    return c ? status(fmu_plant_exit_initialization(plant(c))) : fmi2Error;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    return c ? status(fmu_plant_terminate(plant(c))) : fmi2Error;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    if (!c) return fmi2Error;
    ((instance *)c)->start_time = 0.0;
    return status(fmu_plant_reset(plant(c)));
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    return c ? status(fmu_plant_get_float64(plant(c), vr, nvr, value)) : fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    return c ? status(fmu_plant_set_float64(plant(c), vr, nvr, value)) : fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    return c ? status(fmu_plant_get_int32(plant(c), vr, nvr, value)) : fmi2Error;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    return c ? status(fmu_plant_set_int32(plant(c), vr, nvr, value)) : fmi2Error;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    (void)vr; (void)value;
    return nvr == 0 && c ? fmi2OK : unsupported(c, "fmi2GetBoolean (no Boolean variables)");
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    (void)vr; (void)value;
    return nvr == 0 && c ? fmi2OK : unsupported(c, "fmi2SetBoolean (no Boolean variables)");
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr; (void)value;
    return nvr == 0 && c ? fmi2OK : unsupported(c, "fmi2GetString (no String variables)");
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr; (void)value;
    return nvr == 0 && c ? fmi2OK : unsupported(c, "fmi2SetString (no String variables)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    double reached;
    return c ? status(fmu_plant_do_step(plant(c), currentCommunicationPoint,
                                        communicationStepSize, &reached))
             : fmi2Error;
}

/* ---- not supported -------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate; (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size)
{
    (void)FMUstate; (void)serializedState; (void)size;
    return unsupported(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *FMUstate)
{
    (void)serializedState; (void)size; (void)FMUstate;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[])
{
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return unsupported(c, "fmi2CancelStep (doStep never runs asynchronously)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStatus (doStep never runs asynchronously)");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetRealStatus (doStep never runs asynchronously)");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetIntegerStatus (doStep never runs asynchronously)");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetBooleanStatus (doStep never runs asynchronously)");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStringStatus (doStep never runs asynchronously)");
}
