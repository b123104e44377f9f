foreach(layer low high)
endforeach()
