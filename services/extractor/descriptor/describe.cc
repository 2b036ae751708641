#include "services/extractor/descriptor/describe.h"
