kdes_add_layer(high SOURCES y.cpp DEPENDS kdes_low)
