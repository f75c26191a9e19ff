/* deepcut_file_merge called from C (file_merge_c.c), for file_calls_test.cpp. */
#ifndef DEEPCUT_TESTS_FILE_MERGE_C_H
#define DEEPCUT_TESTS_FILE_MERGE_C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What the C callback saw. */
struct CMergeEvents {
  uint64_t progress; /* DEEPCUT_EVENT_PROGRESS events */
  uint64_t other;    /* warnings and notes */
  uint64_t last_done, last_total;
  int rows_went_back; /* a `done` smaller than the one before */
  uint64_t stop_after; /* stop at this event (1: the first); 0: never */
};

/* Merges `count` files into the flat FLOAT file `flat_output` (deep_output may be NULL) with
   a C callback counting into `events`; returns the DeepcutStatus, the message in `message`
   (of `capacity` bytes) on failure, and the summary's output_samples and parts. */
uint32_t merge_in_c(const char *const *inputs, size_t count, const char *deep_output,
                    const char *flat_output, int64_t block_rows, struct CMergeEvents *events,
                    uint64_t *output_samples, uint32_t *parts, char *message, size_t capacity);

#ifdef __cplusplus
}
#endif

#endif
