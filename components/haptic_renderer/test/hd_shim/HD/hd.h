/* TEST ONLY. The part of the OpenHaptics HD API that Hubot's Geomagic Touch driver calls,
   declared by Hubot for its test stand-in (libhubot_hd_shim.so, hd_shim.cpp), so that the
   driver's logic builds and runs here, where the vendor's SDK is not. The names and signatures
   are the HD API's; the values of the constants are this stand-in's own and need not be the
   vendor's: the driver that runs on the rig is compiled against the vendor's <HD/hd.h> and
   linked with its libHD (HUBOT_WITH_OPENHAPTICS=ON). Nothing here is a test of the vendor's
   library. */
#ifndef HUBOT_TEST_HD_SHIM_HD_H
#define HUBOT_TEST_HD_SHIM_HD_H

#ifdef __cplusplus
extern "C" {
#endif

typedef unsigned int HHD;
typedef unsigned int HDenum;
typedef unsigned int HDerror;
typedef int HDint;
typedef double HDdouble;
typedef unsigned char HDboolean;
typedef const char* HDstring;
typedef unsigned short HDushort;
typedef unsigned long HDSchedulerHandle;
typedef unsigned int HDCallbackCode;
#define HDCALLBACK
typedef HDCallbackCode(HDCALLBACK* HDSchedulerCallback)(void* data);

typedef struct {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
} HDErrorInfo;
#define HD_DEVICE_ERROR(X) (((X).errorCode) != HD_SUCCESS)

#define HD_DEFAULT_DEVICE ((HDstring)0)
#define HD_INVALID_HANDLE 0xFFFFFFFFu
#define HD_CALLBACK_DONE 0u
#define HD_CALLBACK_CONTINUE 1u
#define HD_MAX_SCHEDULER_PRIORITY ((HDushort)0xFFFF)

/* errors */
#define HD_SUCCESS 0x000u
#define HD_DEVICE_NOT_FOUND_SHIM 0x001u /* the stand-in's "no such device" */
#define HD_WARM_MOTORS 0x010u
#define HD_EXCEEDED_MAX_FORCE 0x011u
#define HD_EXCEEDED_MAX_FORCE_IMPULSE 0x012u
#define HD_EXCEEDED_MAX_VELOCITY 0x013u
#define HD_FORCE_ERROR 0x014u
#define HD_DEVICE_FAULT 0x020u
#define HD_DEVICE_ALREADY_INITIATED 0x021u
#define HD_COMM_ERROR 0x022u
#define HD_COMM_CONFIG_ERROR 0x023u
#define HD_TIMER_ERROR 0x024u

/* parameters and capabilities */
#define HD_CURRENT_BUTTONS 0x100u
#define HD_CURRENT_TRANSFORM 0x101u
#define HD_CURRENT_FORCE 0x102u
#define HD_NOMINAL_MAX_FORCE 0x103u
#define HD_MOTOR_TEMPERATURE 0x104u
#define HD_FORCE_OUTPUT 0x200u
#define HD_DEVICE_BUTTON_1 (1 << 0)
#define HD_DEVICE_BUTTON_2 (1 << 1)

/* calibration */
#define HD_CALIBRATION_OK 0x300u
#define HD_CALIBRATION_NEEDS_UPDATE 0x301u
#define HD_CALIBRATION_NEEDS_MANUAL_INPUT 0x302u
#define HD_CALIBRATION_INKWELL (1 << 2)

HHD hdInitDevice(HDstring config_name);
void hdDisableDevice(HHD device);
void hdMakeCurrentDevice(HHD device);
void hdBeginFrame(HHD device);
void hdEndFrame(HHD device);
HDErrorInfo hdGetError(void);
HDstring hdGetErrorString(HDerror code);
void hdEnable(HDenum capability);
void hdGetIntegerv(HDenum name, HDint* values);
void hdGetDoublev(HDenum name, HDdouble* values);
void hdSetDoublev(HDenum name, const HDdouble* values);
HDenum hdCheckCalibration(void);
void hdUpdateCalibration(HDenum style);
void hdStartScheduler(void);
void hdStopScheduler(void);
HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* data,
                                         HDushort priority);
void hdUnschedule(HDSchedulerHandle handle);

#ifdef __cplusplus
}
#endif

#endif
