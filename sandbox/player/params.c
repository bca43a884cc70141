/* Parameter lookup by id: a bisect over the generated, id-sorted table. */
#include "params.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "data.h"

const double *param_values(const char *id) {
    int lo = 0, hi = intro_param_count - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        int c = strcmp(intro_params[mid].id, id);
        if (c == 0) return intro_params[mid].v;
        if (c < 0) lo = mid + 1; else hi = mid - 1;
    }
    fprintf(stderr, "intro: parameter %s is not in this build\n", id);
    exit(3);
}

double param(const char *id) { return param_values(id)[0]; }
