# divitor-scale: the helper of bench/scale (filling an index fast by direct inserts through
# the index's own schema, the PostgreSQL job claim and wake-up measurements). Not part of
# the product: built only when asked for (cmake --build BUILD --target divitor-scale).
add_executable(divitor-scale EXCLUDE_FROM_ALL scale_tool.cpp)
target_link_libraries(divitor-scale PRIVATE divitor_archive)
