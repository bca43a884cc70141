/* Parameter lookup by id (mirrors sandbox/core/params.py's registry, read-only), through the hash of
 * the id (sandbox/release/data_params.py): the release carries the values, not the ids. */
#ifndef PARAMS_H
#define PARAMS_H

/* The components of parameter `id`; exits with a message naming it when the release lacks it
 * (the data and the code disagree: a build error, never a silent default). */
const double *param_values(const char *id);
double param(const char *id);  /* the first component */
/* The same by the id's hash (the size build's form of a call with a literal id). */
const double *param_values_hashed(unsigned hash);
double param_hashed(unsigned hash);
#endif
