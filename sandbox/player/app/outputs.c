/* Output files written beside and renamed over (app/outputs.h). */
#include "app/outputs.h"

#include <errno.h>
#include <string.h>

#include "platform/platform.h"

int output_file(const char *path, const char *what, int (*write)(FILE *out, const void *data),
                const void *data) {
    char temp[4096];
    if (snprintf(temp, sizeof temp, "%s.partial", path) >= (int)sizeof temp) {
        fprintf(stderr, "%s: cannot write %s: the name is too long\n", path, what);
        return 1;
    }
    FILE *out = fopen(temp, "wb");
    int ok = out && !write(out, data);
    int saved = errno;
    if (out && fclose(out)) ok = 0, saved = errno;
    if (ok && platform_replace_file(temp, path)) ok = 0, saved = errno;
    if (!ok) {
        if (out) remove(temp);
        fprintf(stderr, "%s: cannot write %s: %s\n", path, what, strerror(saved));
    }
    return !ok;
}
