// The fixed parts of the report page: its style sheet and its script (zoom/pan, flip/swipe,
// crops, and the self-check that the browser test reads back from the DOM).
#pragma once

namespace ml {

const char* report_page_style();
const char* report_page_script();

}  // namespace ml
