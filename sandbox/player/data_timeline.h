/* The timeline part of the generated data (sandbox/release/data_timeline.py). */
#ifndef DATA_TIMELINE_H
#define DATA_TIMELINE_H
#endif
