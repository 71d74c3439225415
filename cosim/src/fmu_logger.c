/* The logger callback given to every FMU instance (see logging.rs): formats the message
 * into a bounded buffer and hands it to Rust with its full length. Any pointer may be
 * NULL; a NULL format is passed on as NULL, never formatted. */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

void cosim_fmu_message(void *environment, const char *instance_name, int status,
                       const char *category, const char *message, size_t length);

enum { COSIM_MESSAGE_CAPACITY = 4096 };

void cosim_fmu_logger(void *environment, const char *instance_name, int status,
                      const char *category, const char *message, ...) {
  char buffer[COSIM_MESSAGE_CAPACITY];
  int length = -1;
  if (message != NULL) {
    va_list args;
    va_start(args, message);
    length = vsnprintf(buffer, sizeof buffer, message, args);
    va_end(args);
  }
  cosim_fmu_message(environment, instance_name, status, category,
                    length < 0 ? NULL : buffer, length < 0 ? 0 : (size_t)length);
}
