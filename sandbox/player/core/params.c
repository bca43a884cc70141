/* Parameter lookup by id: the id's hash (data_params.py's id_hash), found by walking the
 * generated table of sorted hashes (stored as steps: a walk, not a bisection, reads them; a
 * few hundred additions); the checked build also compares the id itself. The size build calls
 * the _hashed forms for literal ids (sandbox/release/names.py works their hashes out). */
#include "core/params.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data/data.h"

static const double *lookup(unsigned h, const char *id) {
    unsigned at = 0;
    for (int i = 0; i < intro_param_count && (at += intro_param_steps[i]) <= h; i++)
        if (at == h) {
#ifdef INTRO_CHECKED
            if (strcmp(intro_param_ids[i], id)) break; /* another id's hash: not in the data */
#endif
            return intro_params[i].v;
        }
    if (id) fprintf(stderr, "intro: parameter %s is not in this build\n", id);
    else fprintf(stderr, "intro: parameter #%04x is not in this build\n", h);
    exit(3);
}

const double *param_values(const char *id) {
    unsigned h = 0x811c9dc5u ^ intro_param_salt;
    for (const char *c = id; *c; c++) h = (h ^ (unsigned char)*c) * 0x01000193u;
    return lookup((h >> 16 ^ h) & 0xffff, id);
}

double param(const char *id) { return param_values(id)[0]; }

const double *param_values_hashed(unsigned hash) { return lookup(hash, NULL); }

double param_hashed(unsigned hash) { return lookup(hash, NULL)[0]; }
