/* Parameter values (sandbox/release/data_params.py): every parameter, found by the 16-bit
 * salted hash of its id (core/params.c), in the order of the sorted hashes. */
#ifndef DATA_PARAMS_H
#define DATA_PARAMS_H

typedef struct {
    double v[4]; /* its components: 1 for float/int/bool, 2-4 for vectors and colours */
} ParamValue;

extern const unsigned intro_param_salt;
/* The hashes, sorted and no two alike, each as its step from the one before (from 0). */
extern const unsigned short intro_param_steps[];
extern ParamValue intro_params[]; /* writable: timeline/keys.c moves the animated ones */
extern const int intro_param_count;
#ifdef INTRO_CHECKED
extern const char *const intro_param_ids[]; /* the checked build: what each entry is */
#endif
#endif
