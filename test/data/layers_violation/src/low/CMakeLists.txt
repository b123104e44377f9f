kdes_add_layer(low SOURCES x.cpp DEPENDS Eigen3::Eigen)
