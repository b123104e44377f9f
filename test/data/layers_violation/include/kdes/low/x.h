#pragma once
#include "kdes/high/y.h"
