/* deepcut_file_merge from C: default options changed field by field, a C progress callback
   counting events through user_data and stopping when told. Compiled as C (file_merge_c.h). */
#include "file_merge_c.h"

#include <deepcut.h>
#include <string.h>

static int32_t on_event(const DeepcutEvent *event, void *user_data) {
  struct CMergeEvents *e = (struct CMergeEvents *)user_data;
  if (event->kind == DEEPCUT_EVENT_PROGRESS) {
    if (event->done < e->last_done) e->rows_went_back = 1;
    e->last_done = event->done;
    e->last_total = event->total;
    e->progress += 1;
  } else {
    e->other += 1;
  }
  return e->stop_after != 0 && e->progress + e->other >= e->stop_after; /* non-zero: stop */
}

uint32_t merge_in_c(const char *const *inputs, size_t count, const char *deep_output,
                    const char *flat_output, int64_t block_rows, struct CMergeEvents *events,
                    uint64_t *output_samples, uint32_t *parts, char *message, size_t capacity) {
  DeepcutFileOptions options;
  DeepcutFileSummary summary;
  DeepcutStatus status = deepcut_file_options_default(&options);
  if (status != DEEPCUT_STATUS_OK) return (uint32_t)status;
  options.flat_type = DEEPCUT_FLAT_TYPE_FLOAT;
  options.block_rows = block_rows;
  memset(&summary, 0, sizeof summary);
  status = deepcut_file_merge(inputs, count, deep_output, flat_output, &options, on_event, events,
                              &summary);
  if (status != DEEPCUT_STATUS_OK) {
    if (capacity > 0) {
      strncpy(message, deepcut_last_error(), capacity - 1);
      message[capacity - 1] = '\0';
    }
    return (uint32_t)status;
  }
  *output_samples = summary.output_samples;
  *parts = summary.parts;
  return (uint32_t)status;
}
