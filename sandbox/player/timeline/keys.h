/* Keys (mirrors sandbox/timeline/keys.py): the animated parameters' values at t. */
#ifndef TIMELINE_KEYS_H
#define TIMELINE_KEYS_H
/* Write each animated parameter's value at t into intro_params[], where every reader (the
 * uniform tables, param()) finds it: held before its first key and after its last, between
 * keys k and k+1 mix(v_k, v_k+1, ease(p)) as the sandbox computes it. */
void keys_apply(double t);
#endif
