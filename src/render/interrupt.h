// Stopping a render early (SIGINT, SIGTERM): the first signal asks the render loop to stop
// after the pass it is rendering, so that every requested output and the summary are still
// written from whole passes; a second one removes the temporaries and exits at once.
#pragma once

namespace ml {

// Installs the handlers for SIGINT and SIGTERM (the command line does; tests may).
void install_interrupt_handlers();
// Whether a signal asked for a stop.
bool stop_requested();
// The signal that asked for the stop (0: none), for the exit status 128 + signal.
int stop_signal();

}  // namespace ml
