/*
 * fmi2_shim.c: the FMI 2.0 library (binaries/linux64/<modelIdentifier>.so) of every FMU uvms-cosim
 * builds. pythonfmu 0.7's export library sits beside it as <modelIdentifier>_pythonfmu.so and runs the
 * unit; this library is loaded by the host and forwards every fmi2 function to it, after doing three
 * things pythonfmu's library does not (its sources in src/pythonfmu/ of PythonFMU; docs/fmu-build.md):
 *
 * 1. Python in any host. pythonfmu's library does not link libpython, so a non-Python host fails with
 *    "undefined symbol: _Py_NoneStruct" unless it is started with LD_PRELOAD=libpython, PYTHONHOME and
 *    PYTHONPATH. Before loading it, the shim loads libpython with global symbols (UVMS_LIBPYTHON, else
 *    the path recorded at build time in resources/uvms_python.cfg, else its soname) and, for an
 *    interpreter not started yet, points PYTHONHOME and PYTHONPATH (where unset) at the build's
 *    standard library and site-packages. A Python host is left as it is.
 * 2. Errors a user sees. PyLogger::log (Logger.hpp) drops every message unless the host turned debug
 *    logging on, the fatal error of a failed fmi2Instantiate included: hosts say only "failed to
 *    instantiate". The shim instantiates pythonfmu with logging on, passes every message that is not
 *    fmi2OK to the host and fmi2OK ones as fmi2SetDebugLogging asks, checks first what pythonfmu would
 *    crash or stay silent on, and reports a failed instantiate at fmi2Error with its cause and its fix,
 *    through the host's logger and on stderr.
 * 3. No crash at exit. pythonfmu keeps its interpreter state in a namespace-scope
 *    std::shared_ptr<PyState> pyState (PySlaveInstance.cpp): the C++ exit handlers destroy it, then
 *    the library destructor onLibraryUnload -> finalizePythonInterpreter resets it again in _dl_fini,
 *    reading and releasing freed memory (some runs abort: "corrupted double-linked list"). The shim
 *    registers an exit handler that calls finalizePythonInterpreter right after loading pythonfmu's
 *    library, i.e. after that library registered the shared_ptr's destructor: exit handlers run in
 *    reverse order, so the state is released first, in order, and both later resets find a null
 *    pointer. Of several FMUs, the one loaded first (which started Python) finalises last. The shim is
 *    linked with -z nodelete, so that a host's dlclose cannot unload the handler before exit.
 *
 * Built by cosim/native.py: cc -shared -fPIC -O2 -fvisibility=hidden -Wl,-z,nodelete -ldl. No Python
 * headers: the few Python functions it calls are looked up with dlsym.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The FMI 2.0 types and calling conventions (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))
#define CONFIG_NAME "uvms_python.cfg"
#define MESSAGE_SIZE 8192

/* One instance: the host's callbacks, the ones given to pythonfmu (which keeps a pointer to them, so
 * they live here) and the host's debug-logging choice, which pythonfmu never sees. */
typedef struct {
    fmi2CallbackFunctions host;
    fmi2CallbackFunctions inner;
    fmi2Component component;
    char *name;
    int debug;
    size_t n_categories;
    char **categories;
    int instantiating;          /* while set, errors are kept in `failure` for the report, not passed on */
    char failure[MESSAGE_SIZE];
} Shim;

/* What the build recorded about its Python (resources/uvms_python.cfg, key=value lines). */
typedef struct {
    char libpython[PATH_MAX], soname[256], version[32], base_prefix[PATH_MAX], site_packages[PATH_MAX],
        executable[PATH_MAX];
} BuildPython;

#define FORWARDED(X) X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment) \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) X(fmi2SetReal) X(fmi2SetInteger) \
    X(fmi2SetBoolean) X(fmi2SetString) X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) \
    X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) \
    X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives) \
    X(fmi2DoStep) X(fmi2CancelStep) X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) \
    X(fmi2GetBooleanStatus) X(fmi2GetStringStatus)
#define INDEX(name) I_##name,
enum { FORWARDED(INDEX) N_FORWARDED };
#define NAME(name) #name,
static const char *const forwarded_names[] = { FORWARDED(NAME) };

static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;
static void *pythonfmu;                       /* pythonfmu's library: loaded once, never closed */
static void *forwarded[N_FORWARDED];
static void (*release_python_state)(void);   /* its finalizePythonInterpreter */
static int version_warned;

#define INNER(name) ((__typeof__(&name)) forwarded[I_##name])
#define SHIM(c) ((Shim *) (c))

/* ---- messages ---------------------------------------------------------------------------------- */

/* The host's logger takes a printf format: a message is passed with its '%' doubled. */
static void to_host(const Shim *s, fmi2Status status, fmi2String category, const char *message)
{
    size_t n = strlen(message), extra = 0;
    for (size_t i = 0; i < n; i++) extra += message[i] == '%';
    char *format = malloc(n + extra + 1);
    if (!format || !s->host.logger) {
        fprintf(stderr, "%s: %s\n", s->name, message);
        free(format);
        return;
    }
    char *out = format;
    for (size_t i = 0; i < n; i++) {
        *out++ = message[i];
        if (message[i] == '%') *out++ = '%';
    }
    *out = '\0';
    s->host.logger(s->host.componentEnvironment, s->name, status, category, format);
    free(format);
}

static int debug_wanted(const Shim *s, fmi2String category)
{
    if (!s->debug) return 0;
    if (s->n_categories == 0) return 1;
    for (size_t i = 0; i < s->n_categories; i++)
        if (category && strcmp(category, s->categories[i]) == 0) return 1;
    return 0;
}

/* The logger pythonfmu gets: it calls it with a plain message (no printf arguments). */
static void from_pythonfmu(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                           fmi2String category, fmi2String message, ...)
{
    Shim *s = env;
    (void) name;
    if (!message) message = "";
    if (s->instantiating && status >= fmi2Error) {
        snprintf(s->failure, sizeof s->failure, "%s", message);
        return;
    }
    if (status != fmi2OK || debug_wanted(s, category)) to_host(s, status, category, message);
}

/* ---- where things are -------------------------------------------------------------------------- */

static int is_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* This library's path and model identifier (its file name without ".so"). */
static int own_path(char *path, size_t size, char *identifier, size_t id_size)
{
    Dl_info info;
    if (!dladdr((void *) &own_path, &info) || !info.dli_fname) return 0;
    snprintf(path, size, "%s", info.dli_fname);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(identifier, id_size, "%s", base);
    char *dot = strstr(identifier, ".so");
    if (dot) *dot = '\0';
    return 1;
}

/* The folder of a file:// URI (file:///p, file://localhost/p, file:/p), %XX decoded; 0 if not one. */
static int uri_to_path(const char *uri, char *path, size_t size)
{
    if (!uri || strncmp(uri, "file:", 5) != 0) return 0;
    const char *p = uri + 5;
    if (strncmp(p, "//localhost/", 12) == 0) p += 11;
    else if (strncmp(p, "///", 3) == 0) p += 2;
    else if (p[0] == '/' && p[1] == '/') return 0;          /* a remote host */
    size_t n = 0;
    for (; *p && n + 1 < size; p++) {
        unsigned int byte;
        if (p[0] == '%' && p[1] && p[2] && sscanf(p + 1, "%2x", &byte) == 1) {
            path[n++] = (char) byte;
            p += 2;
        } else {
            path[n++] = *p;
        }
    }
    path[n] = '\0';
    while (n > 1 && path[n - 1] == '/') path[--n] = '\0';
    return n > 0;
}

static void read_build_python(const char *resources, BuildPython *b)
{
    char path[PATH_MAX], line[PATH_MAX + 64];
    memset(b, 0, sizeof *b);
    snprintf(path, sizeof path, "%s/%s", resources, CONFIG_NAME);
    FILE *f = fopen(path, "r");
    if (!f) return;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        char *value = strchr(line, '=');
        if (!value) continue;
        *value++ = '\0';
        if (strcmp(line, "libpython") == 0) snprintf(b->libpython, sizeof b->libpython, "%s", value);
        else if (strcmp(line, "soname") == 0) snprintf(b->soname, sizeof b->soname, "%s", value);
        else if (strcmp(line, "version") == 0) snprintf(b->version, sizeof b->version, "%s", value);
        else if (strcmp(line, "base_prefix") == 0) snprintf(b->base_prefix, sizeof b->base_prefix, "%s", value);
        else if (strcmp(line, "site_packages") == 0) snprintf(b->site_packages, sizeof b->site_packages, "%s", value);
        else if (strcmp(line, "executable") == 0) snprintf(b->executable, sizeof b->executable, "%s", value);
    }
    fclose(f);
}

/* ---- Python ------------------------------------------------------------------------------------ */

/* "3.11" of the Python whose symbols the process has, and in `where` the file that has them. */
static void running_python(char *version, size_t size, char *where, size_t where_size)
{
    const char *(*get_version)(void) = dlsym(RTLD_DEFAULT, "Py_GetVersion");
    Dl_info info;
    snprintf(version, size, "?");
    snprintf(where, where_size, "?");
    if (!get_version) return;
    int major = 0, minor = 0;
    if (sscanf(get_version(), "%d.%d", &major, &minor) == 2) snprintf(version, size, "%d.%d", major, minor);
    if (dladdr((void *) get_version, &info) && info.dli_fname) snprintf(where, where_size, "%s", info.dli_fname);
}

/* Loads libpython with global symbols unless the process has Python already; 0 and `cause`, `fix` if
 * no candidate loads. */
static int load_libpython(const BuildPython *b, char *cause, char *fix, size_t size)
{
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return 1;
    const char *given = getenv("UVMS_LIBPYTHON");
    const char *candidates[3] = { 0 };
    int n = 0;
    if (given && *given) candidates[n++] = given;          /* the user's choice: no other is tried */
    else {
        if (b->libpython[0]) candidates[n++] = b->libpython;
        if (b->soname[0]) candidates[n++] = b->soname;
    }
    char tried[MESSAGE_SIZE / 2] = "";
    for (int i = 0; i < n; i++) {
        if (dlopen(candidates[i], RTLD_NOW | RTLD_GLOBAL) && dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return 1;
        const char *why = dlerror();
        size_t used = strlen(tried);
        snprintf(tried + used, sizeof tried - used, "%s%s (%s)", used ? "; " : "", candidates[i],
                 why ? why : "it has no Py_IsInitialized");
    }
    snprintf(cause, size, "this host has no Python and no shared libpython was found: tried %s",
             n ? tried : "nothing (UVMS_LIBPYTHON is unset and resources/" CONFIG_NAME " records no libpython)");
    snprintf(fix, size, "set UVMS_LIBPYTHON to the shared libpython of a Python %s with numpy installed "
             "(e.g. `python3 -c \"import sysconfig; print(sysconfig.get_config_var('LIBDIR'))\"` names its "
             "folder; a Python built without --enable-shared has none), or run the FMU in a Python host",
             b->version[0] ? b->version : "3");
    return 0;
}

/* For an interpreter the FMU is about to start: PYTHONHOME and PYTHONPATH where unset, from the build;
 * 0 and `cause`, `fix` where its standard library is not there (Python would abort the host). */
static int prepare_interpreter(const BuildPython *b, char *cause, char *fix, size_t size)
{
    int (*initialized)(void) = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (initialized()) return 1;
    char version[32], where[PATH_MAX], os_py[PATH_MAX + 64];
    running_python(version, sizeof version, where, sizeof where);
    const char *home = getenv("PYTHONHOME");
    if (!home || !*home) {
        snprintf(os_py, sizeof os_py, "%s/lib/python%s/os.py", b->base_prefix, version);
        if (!b->base_prefix[0] || !is_file(os_py)) {
            snprintf(cause, size, "the standard library of the Python in %s (%s) was not found: %s",
                     where, version, b->base_prefix[0] ? os_py : "the build recorded no prefix");
            snprintf(fix, size, "set PYTHONHOME to the prefix of that Python (the folder with lib/python%s/os.py)",
                     version);
            return 0;
        }
        setenv("PYTHONHOME", b->base_prefix, 0);
        home = b->base_prefix;
    }
    char first[PATH_MAX];
    snprintf(first, sizeof first, "%.*s", (int) strcspn(home, ":"), home);
    snprintf(os_py, sizeof os_py, "%s/lib/python%s/os.py", first, version);
    if (!is_file(os_py)) {
        snprintf(cause, size, "PYTHONHOME=%s holds no standard library of the Python in %s (%s): %s does not exist",
                 home, where, version, os_py);
        snprintf(fix, size, "set PYTHONHOME to the prefix of that Python (sys.base_prefix, not a virtual "
                 "environment's folder), or unset it");
        return 0;
    }
    const char *path = getenv("PYTHONPATH");
    if ((!path || !*path) && b->site_packages[0] && is_dir(b->site_packages))
        setenv("PYTHONPATH", b->site_packages, 0);
    return 1;
}

/* The state pythonfmu's library keeps, released while everything is alive (header, point 3). */
static void release_at_exit(void)
{
    release_python_state();
}

static int load_pythonfmu(const char *own, char *cause, char *fix, size_t size)
{
    if (pythonfmu) return 1;
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%.*s_pythonfmu.so", (int) (strlen(own) - 3), own);
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        snprintf(cause, size, "pythonfmu's library could not be loaded: %s", dlerror());
        snprintf(fix, size, "the FMU is incomplete or was built for another system: rebuild it with "
                 "`python -m cosim build` (Linux x86_64)");
        return 0;
    }
    for (int i = 0; i < N_FORWARDED; i++) {
        forwarded[i] = dlsym(library, forwarded_names[i]);
        if (!forwarded[i]) {
            snprintf(cause, size, "pythonfmu's library %s has no %s", path, forwarded_names[i]);
            snprintf(fix, size, "rebuild the FMU with `python -m cosim build` and pythonfmu 0.7");
            return 0;
        }
    }
    *(void **) &release_python_state = dlsym(library, "finalizePythonInterpreter");
    if (release_python_state) atexit(release_at_exit);
    pythonfmu = library;
    return 1;
}

/* ---- instantiation ----------------------------------------------------------------------------- */

static void free_shim(Shim *s)
{
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    free(s->name);
    free(s);
}

/* A failed fmi2Instantiate, said at fmi2Error to the host's logger and on stderr. */
static fmi2Component fail(Shim *s, const char *identifier, const char *cause, const char *fix)
{
    char message[3 * MESSAGE_SIZE];
    snprintf(message, sizeof message, "the %s FMU could not be instantiated: %s\nFix: %s", identifier, cause, fix);
    to_host(s, fmi2Error, "logStatusError", message);
    fprintf(stderr, "[%s] error: %s\n", s->name, message);
    fflush(stderr);
    free_shim(s);
    return NULL;
}

/* The fix of pythonfmu's own failure, from its text: an FMU missing its own modules, a package the
 * host's Python lacks (named by "No module named '...'"), or an error of the unit's Python code. */
static void fix_of(const char *cause, const BuildPython *b, char *fix, size_t size)
{
    char version[32], where[PATH_MAX], package[128] = "numpy";
    running_python(version, sizeof version, where, sizeof where);
    const char *named = strstr(cause, "No module named '");
    if (named) {
        named += strlen("No module named '");
        snprintf(package, sizeof package, "%.*s", (int) strcspn(named, ".'\\"), named);
    }
    if (strstr(cause, "FMU is incomplete"))
        snprintf(fix, size, "extract the FMU again, or rebuild it with `python -m cosim build`");
    else if (strstr(cause, "ModuleNotFoundError") || strstr(cause, "ImportError"))
        snprintf(fix, size, "`pip install %s` into the Python that runs the FMU, Python %s (from %s), e.g. "
                 "`python%s -m pip install %s` with that Python; the FMU was built with Python %s (%s), whose "
                 "environment has every package it needs", package, version, where, version, package,
                 b->version[0] ? b->version : "?", b->executable[0] ? b->executable : "?");
    else
        snprintf(fix, size, "the FMU's Python code failed as it started (Python %s from %s; built with Python %s): "
                 "the cause above names the error", version, where, b->version[0] ? b->version : "?");
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Shim *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    if (functions) s->host = *functions;
    s->name = strdup(instanceName ? instanceName : "");
    s->debug = loggingOn;
    s->inner = (fmi2CallbackFunctions) { from_pythonfmu, s->host.allocateMemory, s->host.freeMemory, NULL, s };
    if (!s->name) { free(s); return NULL; }

    char own[PATH_MAX], identifier[256], resources[PATH_MAX], file[2 * PATH_MAX], module[512] = "";
    char cause[MESSAGE_SIZE], fix[MESSAGE_SIZE];
    if (!own_path(own, sizeof own, identifier, sizeof identifier))
        return fail(s, "?", "the shim cannot find its own library file (dladdr failed)", "load the FMU's library by its path");
    if (!uri_to_path(fmuResourceLocation, resources, sizeof resources) || !is_dir(resources)) {
        snprintf(cause, sizeof cause, "its resources folder %s is not a local folder that exists",
                 fmuResourceLocation ? fmuResourceLocation : "(none given)");
        return fail(s, identifier, cause, "give fmi2Instantiate the file:// URI of the extracted FMU's resources "
                    "folder (FMI 2.0: fmuResourceLocation)");
    }
    snprintf(file, sizeof file, "%s/slavemodule.txt", resources);
    FILE *f = fopen(file, "r");
    if (f) {
        if (!fgets(module, sizeof module, f)) module[0] = '\0';
        fclose(f);
        module[strcspn(module, "\r\n")] = '\0';
    }
    if (!module[0]) {
        snprintf(cause, sizeof cause, "%s is missing or empty: it names the FMU's Python entry module", file);
        return fail(s, identifier, cause, "the FMU is incomplete: extract it again or rebuild it with `python -m cosim build`");
    }
    snprintf(file, sizeof file, "%s/%s.py", resources, module);
    if (!is_file(file)) {
        snprintf(cause, sizeof cause, "its entry script %s is missing", file);
        return fail(s, identifier, cause, "the FMU is incomplete: extract it again or rebuild it with `python -m cosim build`");
    }

    BuildPython b;
    read_build_python(resources, &b);
    pthread_mutex_lock(&load_lock);
    int ready = load_libpython(&b, cause, fix, sizeof cause) && prepare_interpreter(&b, cause, fix, sizeof cause)
                && load_pythonfmu(own, cause, fix, sizeof cause);
    int warn = 0;
    char version[32], where[PATH_MAX];
    if (ready) {
        running_python(version, sizeof version, where, sizeof where);
        warn = !version_warned && b.version[0] && strcmp(version, b.version) != 0;
        version_warned |= warn;
    }
    pthread_mutex_unlock(&load_lock);
    if (!ready) return fail(s, identifier, cause, fix);
    if (warn) {
        snprintf(cause, sizeof cause, "the %s FMU was built for Python %s (%s) and runs in Python %s (%s): if it "
                 "fails, run it with a Python %s", identifier, b.version, b.executable, version, where, b.version);
        to_host(s, fmi2Warning, "logStatusWarning", cause);
    }

    char location[PATH_MAX + 8];
    snprintf(location, sizeof location, "file://%s", resources);       /* the form pythonfmu parses */
    s->instantiating = 1;
    s->component = INNER(fmi2Instantiate)(instanceName, fmuType, fmuGUID, location, &s->inner, visible, 1);
    s->instantiating = 0;
    if (!s->component) {
        const char *reason = s->failure[0] ? s->failure : "pythonfmu's fmi2Instantiate failed without a message";
        snprintf(cause, sizeof cause, "%s", reason);
        fix_of(cause, &b, fix, sizeof fix);
        return fail(s, identifier, cause, fix);
    }
    if (s->failure[0]) to_host(s, fmi2Error, "logStatusError", s->failure);
    return s;
}

/* ---- forwarding -------------------------------------------------------------------------------- */

EXPORT void fmi2FreeInstance(fmi2Component c)
{
    if (!c) return;
    INNER(fmi2FreeInstance)(SHIM(c)->component);     /* may still log through the shim: freed after */
    free_shim(SHIM(c));
}

/* Kept by the shim: pythonfmu's own logging stays on, so that its errors always reach the host. */
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                      const fmi2String categories[])
{
    if (!c) return fmi2Error;
    Shim *s = SHIM(c);
    char **copy = nCategories ? calloc(nCategories, sizeof *copy) : NULL;
    if (nCategories && !copy) return fmi2Error;
    for (size_t i = 0; i < nCategories; i++) {
        copy[i] = strdup(categories[i] ? categories[i] : "");
        if (!copy[i]) {
            while (i--) free(copy[i]);
            free(copy);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->debug = loggingOn, s->categories = copy, s->n_categories = nCategories;
    return fmi2OK;
}

#define C (SHIM(c)->component)
#define GUARD if (!c) return fmi2Error

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                      fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{ GUARD; return INNER(fmi2SetupExperiment)(C, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime); }
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { GUARD; return INNER(fmi2EnterInitializationMode)(C); }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { GUARD; return INNER(fmi2ExitInitializationMode)(C); }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { GUARD; return INNER(fmi2Terminate)(C); }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { GUARD; return INNER(fmi2Reset)(C); }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{ GUARD; return INNER(fmi2GetReal)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{ GUARD; return INNER(fmi2GetInteger)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{ GUARD; return INNER(fmi2GetBoolean)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{ GUARD; return INNER(fmi2GetString)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{ GUARD; return INNER(fmi2SetReal)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{ GUARD; return INNER(fmi2SetInteger)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{ GUARD; return INNER(fmi2SetBoolean)(C, vr, nvr, value); }
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{ GUARD; return INNER(fmi2SetString)(C, vr, nvr, value); }

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) { GUARD; return INNER(fmi2GetFMUstate)(C, state); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) { GUARD; return INNER(fmi2SetFMUstate)(C, state); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) { GUARD; return INNER(fmi2FreeFMUstate)(C, state); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{ GUARD; return INNER(fmi2SerializedFMUstateSize)(C, state, size); }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{ GUARD; return INNER(fmi2SerializeFMUstate)(C, state, bytes, size); }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{ GUARD; return INNER(fmi2DeSerializeFMUstate)(C, bytes, size, state); }

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown,
                                               const fmi2ValueReference known[], size_t n_known,
                                               const fmi2Real dv_known[], fmi2Real dv_unknown[])
{ GUARD; return INNER(fmi2GetDirectionalDerivative)(C, unknown, n_unknown, known, n_known, dv_known, dv_unknown); }
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                              const fmi2Integer order[], const fmi2Real value[])
{ GUARD; return INNER(fmi2SetRealInputDerivatives)(C, vr, nvr, order, value); }
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                               const fmi2Integer order[], fmi2Real value[])
{ GUARD; return INNER(fmi2GetRealOutputDerivatives)(C, vr, nvr, order, value); }

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                             fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{ GUARD; return INNER(fmi2DoStep)(C, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint); }
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { GUARD; return INNER(fmi2CancelStep)(C); }

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{ GUARD; return INNER(fmi2GetStatus)(C, s, value); }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{ GUARD; return INNER(fmi2GetRealStatus)(C, s, value); }
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{ GUARD; return INNER(fmi2GetIntegerStatus)(C, s, value); }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{ GUARD; return INNER(fmi2GetBooleanStatus)(C, s, value); }
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{ GUARD; return INNER(fmi2GetStringStatus)(C, s, value); }
