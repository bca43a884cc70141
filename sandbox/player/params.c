/* Parameter lookup by id: the id's hash (data_params.py's id_hash), bisected in the generated,
 * hash-sorted table; the checked build also compares the id itself. */
#include "params.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data.h"

static unsigned id_hash(const char *id) {
    unsigned h = 0x811c9dc5u ^ intro_param_salt;
    while (*id) h = (h ^ (unsigned char)*id++) * 0x01000193u;
    return (h >> 16 ^ h) & 0xffff;
}

const double *param_values(const char *id) {
    unsigned h = id_hash(id);
    int lo = 0, hi = intro_param_count - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (intro_param_hashes[mid] == h) {
#ifdef INTRO_CHECKED
            if (strcmp(intro_param_ids[mid], id)) break; /* another id's hash: not in the data */
#endif
            return intro_params[mid].v;
        }
        if (intro_param_hashes[mid] < h) lo = mid + 1; else hi = mid - 1;
    }
    fprintf(stderr, "intro: parameter %s is not in this build\n", id);
    exit(3);
}

double param(const char *id) { return param_values(id)[0]; }
