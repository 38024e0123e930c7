qs_add_test(test_nurbs SOURCES KnotVectorTest.cpp NurbsCurveTest.cpp NurbsSurfaceTest.cpp SurfaceFitTest.cpp GridEvaluatorTest.cpp LIBS qs_core)
