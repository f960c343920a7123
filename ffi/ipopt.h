/* The header bindgen reads: Ipopt's C interface (IpStdCInterface.h), which
 * also pulls in the ApplicationReturnStatus / AlgorithmMode enums. */
#include <IpStdCInterface.h>
