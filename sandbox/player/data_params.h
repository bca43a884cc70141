/* Parameter values (sandbox/release/data_params.py): every parameter, sorted by id. */
#ifndef DATA_PARAMS_H
#define DATA_PARAMS_H

typedef struct {
    const char *id;   /* stable dotted id, e.g. "earth.fraction" */
    int count;        /* components: 1 for float/int/bool, 2-4 for vectors and colours */
    double v[4];
} ParamValue;

extern const ParamValue intro_params[];
extern const int intro_param_count;
#endif
