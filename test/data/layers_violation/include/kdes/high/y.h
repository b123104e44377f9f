#pragma once
#include "kdes/low/x.h"
